"""The recorder's and the bag-replay driver's parameter tables (ROS-free): what the nodes declare
and the launcher checks a scenario against (mfi_common.param_spec)."""

from __future__ import annotations

from mfi_common import bag_format, cpu_weight, topics
from mfi_common.param_spec import ParamSpec

# ----------------------------------------------------------------------------------- recorder
#: Default recording: every topic of the graph but the start-up barrier (its latched heartbeats
#: are start-up chatter, not run data).
DEFAULT_TOPICS = [name for name in topics.TOPIC_TYPES if name != topics.READY]
#: Topics a run may lack: recorded when present, not waited for (the attitude setpoint, and the
#: 6-DOF topics, which an attitude-only graph has no publisher of: waiting for them would hold the
#: start-up barrier until its timeout). When they do exist no sample is lost all the same: their
#: publishers wait for the recorder's subscription (expected_subscribers) before the plant starts.
DEFAULT_OPTIONAL = [topics.SETPOINT, topics.POSITION_SETPOINT, topics.MOCAP_POSE,
                    topics.MOCAP_TWIST, topics.MOCAP_WINGBEAT, topics.POSITION_ATTITUDE_SETPOINT]
#: Default segment period [s of sim time]: 75 wingbeats at the nominal 150 Hz. A SIGKILL loses at
#: most two periods, 150 wingbeats: about 0.2 s of wall time at the lockstep speed target
#: (750 wingbeats/s), and bounded by DEFAULT_FLUSH_WALL_PERIOD_S in slower runs.
DEFAULT_FLUSH_PERIOD_S = 0.5
#: Default wall-clock bound on unflushed data [s] (covers slow or stalled runs).
DEFAULT_FLUSH_WALL_PERIOD_S = 1.0
#: Upper bound of the flush periods [s]: one hour, far beyond any useful segment.
MAX_PERIOD_S = 3600.0
#: Default bag size budget [bytes]: 4 GiB, about four minutes of the full graph at the lockstep
#: speed target (~17 MB/s of recorded data); a longer recording asks for it.
DEFAULT_SIZE_BUDGET_BYTES = 4 * 2**30
#: Largest budget that can be asked for [bytes] (1 PiB: no disk here comes near it).
MAX_SIZE_BUDGET_BYTES = 2**50
#: Disk space the recorder always leaves free [bytes]: room for the logs, the other programs and
#: the bag's own metadata rewrite.
FREE_SPACE_MARGIN_BYTES = 512 * 2**20

RECORDER_PARAMS = (
    ParamSpec('output', '', 'Bag directory to create (must not exist).'),
    ParamSpec('storage', 'mcap', 'rosbag2 storage plugin.',
              choices=tuple(bag_format.STORAGE_SUFFIX)),
    ParamSpec('topics', list(DEFAULT_TOPICS),
              "Topics to record: 'name' (topics.py) or 'name:pkg/msg/Type'."),
    ParamSpec('optional_topics', list(DEFAULT_OPTIONAL),
              'Topics recorded if present but not awaited by the ready barrier.'),
    ParamSpec('flush_period_s', DEFAULT_FLUSH_PERIOD_S,
              'Sim time per bag segment [s]; 0 = no sim-time split.', low=0.0, high=MAX_PERIOD_S),
    ParamSpec('flush_wall_period_s', DEFAULT_FLUSH_WALL_PERIOD_S,
              'Wall-clock bound on unflushed data [s]; 0 = none.', low=0.0, high=MAX_PERIOD_S),
    ParamSpec('size_budget_bytes', DEFAULT_SIZE_BUDGET_BYTES,
              'Largest bag [bytes]: beyond it (or when the disk keeps less than '
              f'{FREE_SPACE_MARGIN_BYTES // 2**20} MiB free) the bag is closed and the recorder '
              'stops with an error.', low=1, high=MAX_SIZE_BUDGET_BYTES),
    ParamSpec('cpu_nice', cpu_weight.MIN_NICE,
              'Lower the CPU weight of this process to this nice value (0: unchanged; '
              'mfi_common.cpu_weight); for a paced rig on an otherwise idle machine only: a '
              'recorder behind its input loses what it has not taken when it is stopped.',
              low=cpu_weight.MIN_NICE, high=cpu_weight.MAX_NICE),
)

# -------------------------------------------------------------------------------- bag replay
#: Default liveness bound [s, wall]: far above a controller's per-wingbeat work (~ms), short
#: enough that a dead peer ends the run quickly.
DEFAULT_LIVENESS_TIMEOUT_S = 5.0
#: Default start-up bound [s, wall]: process start and localhost discovery take a few seconds.
DEFAULT_STARTUP_TIMEOUT_S = 30.0
#: Bounds of the timeouts [s]: 10 ms (below that, scheduling noise) to one hour.
MIN_TIMEOUT_S, MAX_TIMEOUT_S = 0.01, 3600.0
#: Bounds of the paced real-time factor [-].
MIN_RTF, MAX_RTF = 1e-3, 1e3

BAG_REPLAY_PARAMS = (
    ParamSpec('bag', '', 'Bag directory to replay.'),
    ParamSpec('mode', 'lockstep', 'Time mode.', choices=('lockstep', 'paced')),
    ParamSpec('real_time_factor', 1.0, 'Paced: sim seconds per wall second.', low=MIN_RTF,
              high=MAX_RTF),
    ParamSpec('liveness_timeout_s', DEFAULT_LIVENESS_TIMEOUT_S,
              'Lockstep: bound on the wait for each command [s].', low=MIN_TIMEOUT_S,
              high=MAX_TIMEOUT_S),
    ParamSpec('startup_timeout_s', DEFAULT_STARTUP_TIMEOUT_S, 'Bound on the start-up barrier [s].',
              low=MIN_TIMEOUT_S, high=MAX_TIMEOUT_S),
    ParamSpec('wait_for', [''],
              'Nodes whose ready Heartbeat is awaited before the first wingbeat.'),
    ParamSpec('compare_commands', True, "Compare received commands with the bag's."),
)

# ------------------------------------------------------------------------------ flight driver
#: Numbers per flight of `resets`: roll, pitch, yaw [rad], body rates x, y, z [rad/s].
RESET_ROW = 6
FLIGHT_DRIVER_PARAMS = (
    ParamSpec('num_wingbeats', 1, "Wingbeats per flight: command index num_wingbeats (the "
              "plant's num_wingbeats) closes a flight.", low=1, high=10_000_000),
    ParamSpec('resets', [0.0] * RESET_ROW,
              'Initial state of flight 1, 2, ...: flat rows of (roll, pitch, yaw [rad], w_x, '
              'w_y, w_z [rad/s, body]); flight 0 starts from the plant\'s initial.* parameters.'),
    ParamSpec('reset_thorax', True, "Reset: the plant's initial.thorax again (else keep it)."),
)
