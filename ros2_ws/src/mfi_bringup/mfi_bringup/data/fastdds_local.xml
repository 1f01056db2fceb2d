<?xml version="1.0" encoding="UTF-8" ?>
<!-- Runs on one host (mfi_bringup.launcher): shared memory with a patient port watchdog. Fast DDS's
     default healthy_check_timeout_ms, 1000, lets the other processes declare the ports of a node
     stopped for a second or two (SIGSTOP, a stall) dead: what was queued for it is dropped, its
     ports are made anew, and it misses messages for seconds after it resumes (issue 14). 10 s is
     twice the plant's default liveness timeout (5 s): a stall the plant tolerates loses nothing.
     With ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, rmw_fastrtps (Jazzy) appends its own shared-
     memory and UDPv4 (discovery) transports after this one; the ports keep this one's setting.
     A node started by hand gets the same with FASTRTPS_DEFAULT_PROFILES_FILE=<this file>. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>shm_patient</transport_id>
      <type>SHM</type>
      <healthy_check_timeout_ms>10000</healthy_check_timeout_ms>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="local_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>shm_patient</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
