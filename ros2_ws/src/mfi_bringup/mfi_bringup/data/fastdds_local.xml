<?xml version="1.0" encoding="UTF-8" ?>
<!-- Runs on one host (mfi_bringup.launcher); why (issue 14): a node that stops for a while
     (SIGSTOP, a stall) must get what was sent to it once it resumes.
     1. Shared memory with a patient port watchdog. With Fast DDS's default healthy_check_timeout_ms,
        1000, the other processes declare the ports of a node silent for a second or two dead:
        what was queued for it is dropped and its ports are made anew. 10 s is twice the plant's
        default liveness timeout (5 s). With ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, rmw_fastrtps
        (Jazzy) appends its own shared-memory and UDPv4 (discovery) transports after this one; the
        ports keep this one's setting.
     2. Reliable writers announce what they hold (HEARTBEAT) every 100 ms, not every 3 s: a message
        lost anyway (seen: writers to a node stopped at an unlucky moment block for a second on
        its port, then drop) is sent again within about 100 ms of the resume, not up to 3 s later.
     3. Every participant announces itself (DATA(p)) every 100 ms for its first 10 s, not 5 times
        and then every 3 s: a participant only learns of one created before it from that one's
        announcements, so a node built early (the sensors, in 0.5 s) was found by the plant
        (built last) only at its next 3-s announcement: 1-3 s of every start-up (issue 12,
        docs/performance.md). 100 announcements of a few hundred bytes per participant, on the
        loopback, once.
     A node started by hand gets the same with FASTRTPS_DEFAULT_PROFILES_FILE=<this file>. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>shm_patient</transport_id>
      <type>SHM</type>
      <healthy_check_timeout_ms>10000</healthy_check_timeout_ms>
    </transport_descriptor>
  </transport_descriptors>
  <data_writer profile_name="local_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
    </times>
  </data_writer>
  <participant profile_name="local_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>shm_patient</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>200</count>
            <period><sec>0</sec><nanosec>50000000</nanosec></period>
          </initialAnnouncements>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
