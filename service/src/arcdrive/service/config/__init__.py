"""Daemon configuration, validated at start (``load_config``). Each key is declared once, with
``setting`` (default, range, meaning; the unit is its name's suffix): in ``schema.py``, whose
``TABLES`` also holds [drive.faults] (the drive's ``FaultPlan``) and the law's gains (the
laws' config dataclasses), and ``python -m arcdrive.service.config`` prints them all as a
reference. Format (every key
optional except at least one axis; units in the names; the values shown are the defaults,
or an example where a key has none):

    [loop]
    period_s = 0.0004            # T_s
    clock = "realtime"           # synchronous drive cycles (protocol.can.cyclic); or "lockstep":
                                 # each cycle waits for the drive's answer (experiments)
    lockstep_timeout_s = 0.05    # lockstep: no answer within this = a missed cycle
    cpu = 1                      # optional: pin the loop thread (os.sched_setaffinity)
    fifo_priority = 50           # optional: SCHED_FIFO when permitted, else a log line
    process_fifo_priority = 10   # optional: SCHED_FIFO for every other thread of the daemon,
                                 # zenoh's included (inherited: set before the session opens)
    spin_s = 0.0                 # busy-wait before each deadline (costs a core)
    cpu_latency_us = 0           # optional: hold every CPU's wake-up latency at this while the
                                 # daemon runs (/dev/cpu_dma_latency; 0 = idle CPUs poll, which
                                 # costs power); not permitted: a log line
    gil_switch_s = 0.0001        # sys.setswitchinterval: GIL hand-over latency to the loop
    split = true                 # DCARC streams a 100 ms horizon, the drive closes u_s (real
                                 # time; zenoh, CAN FD or in-process drive; service/README.md);
                                 # false: u every cycle (lockstep, PID, classic CAN always are)
    split_every = 8              # split: one exchange every 8 periods (3.2 ms); the drive runs
                                 # the SYNCs between from its horizon (1: every period)

    [zenoh]                      # a key not given: the config_file's value, else the default
    mode = "peer"                # or "client": behind a router (routers forward for clients)
    listen = ["tcp/127.0.0.1:17400"]   # default []: listen nowhere
    connect = ["tcp/127.0.0.1:17401"]  # default []
    multicast_scouting = false
    config_file = "daemon.json5" # optional zenoh JSON5 config (usrpwd, TLS, ACL); keys above override it
    connect_timeout_s = 5.0      # connect: no endpoint answers (or auth refused) in this -> start fails
    allow_insecure = false       # endpoints beyond loopback need usrpwd or mutual TLS unless true

    [stream]
    telemetry_batch = 50         # samples per Telemetry message
    estimates_rate_hz = 100.0    # >= 100
    status_rate_hz = 10.0
    queue_size = 1024            # publisher queue; a full queue drops and counts

    [intake]
    sessions_max = 65536         # client sessions remembered (replay guard); full: the least
                                 # recently used idle one is forgotten
    session_idle_min_s = 10.0    # a session used more recently is never forgotten

    [axes.x]                     # one table per axis; the name is the key's <axis>
    law = "DCARC1"               # DCARC1 | DCARC2 | PID; or, with gains, the table below
    record_path = "x.arrow"      # optional: a recording series, a new file per start:
                                 # x-<UTC start>-<segment>.arrow (Arrow IPC) or .csv
    record_rotate_mb = 256.0     # a new segment once the current file is this big
    record_keep = 20             # files of the series kept; the oldest are deleted
    record_required = false      # refuse to start if the recording cannot be written (else: run
                                 # with it degraded, lost rows counted)
    [axes.x.law]                 # instead of law = "...": the law, its gains, its extensions
    name = "DCARC1"
    extensions_file = "x.extensions.toml"  # relative to the working directory; default:
                                 # <axis>.extensions.toml beside this file; what `arcdrive
                                 # augment` sent, kept across
                                 # restarts (protocol/extensions_toml.py)
    k1_per_s = 400.0             # a gain: any field of the law's config, applied to this law
    gamma = [25, 10, 10, 500, 500, 500, 500, 100, 100, 1200]  # (SelectLaw to another uses its
                                 # defaults). DcarcConfig (DCARC1, DCARC2): k1_per_s, theta_min,
                                 # theta_max, theta0, gamma, pitch_m, harmonics, [robust];
                                 # PidConfig (PID): k_p_v_per_m, k_i_v_per_m_per_s,
                                 # k_d_v_per_m_s, mass_ff, viscous_ff, coulomb_ff
    [axes.x.law.robust]          # eq. (38), DCARC only
    k_p1 = 20.0
    k_p2 = 30.0
    epsilon = 10.0
    p0_m_s = 0.02
    c = 200000.0
    delta_d_v = 0.1
    ks_max = 40.0                # the cap on k_s'
    [axes.x.drive]
    backend = "inprocess"        # or zenoh | can; inprocess: a plant the composer passes in
    interface = "virtual"        # can: python-can interface (socketcan, virtual, udp_multicast)
    channel = "arcdrive"         # can: can0 / a virtual bus name / a multicast group
    port = 43100                 # can/udp_multicast only
    node_id = 1                  # can: CiA 402 node id
    fd = true                    # can: the split exchange in CAN FD frames (false: classic CAN)
    [axes.x.drive.faults]        # optional: injected link faults (tests, soak; drive/FAULTS.md)
    loss_p = 0.0                 # probability a feedback frame is lost, [0, 1]
    max_consecutive_loss = 0     # > 0: random losses stop after this many in a row
    delay_cycles = 0             # every feedback frame arrives this many cycles late
    duplicate_p = 0.0            # a frame arrives again after its successor
    reorder_p = 0.0              # a frame arrives after its successor
    corrupt_p = 0.0              # 1-3 bytes of a frame flipped (the codec rejects most)
    command_loss_p = 0.0         # a DriveCommand never leaves
    seed = 0                     # the faults are a deterministic function of the seed
    [axes.x.safety]
    stroke_min_m = -0.19
    stroke_max_m = 0.19
    u_limit_v = 10.0
    watchdog_s = 0.05            # no fresh feedback for this long: FEEDBACK_WATCHDOG, safe stop
    tracking_error_max_m = 0.001 # following-error window: |e| beyond it: TRACKING_ERROR
    v_max_m_s = 2.0
    a_max_m_s2 = 50.0
    omega_max_rad_s = 200.0
    stop_decel_m_s2 = 5.0
    [axes.x.motion]
    sine_ramp_s = 1.0
    start_tolerance_m = 0.001
"""
from arcdrive.service.config.load import load_config
from arcdrive.service.config.schema import (
    AxisConfig, ClockMode, DaemonConfig, DriveConfig, LoopConfig, MotionConfig, SafetyConfig,
    StreamConfig, ZenohConfig)

__all__ = ["load_config", "AxisConfig", "ClockMode", "DaemonConfig", "DriveConfig", "LoopConfig",
           "MotionConfig", "SafetyConfig", "StreamConfig", "ZenohConfig"]
