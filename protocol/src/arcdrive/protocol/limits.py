"""Protocol-level ranges: what the wire accepts, not what a given machine tolerates.

They are sanity bounds far beyond any iron-core linear stage (the configured stroke, voltage
and speed limits are checked by the daemon, which rejects with a typed Reason). A value beyond
them is a corrupted or misunderstood message, so decoders raise ``OutOfRange``.
"""
import math

POSITION_MAX_M = 10.0  # |y|, |y_d|, move targets, sinusoid offset + amplitude
ERROR_MAX_M = 20.0  # |e| = |y - y_d| can reach twice the position range
VOLTAGE_MAX_V = 100.0  # |u|: the drive's command input, volts
P_MAX = 1.0e6  # |p|, the sliding-like variable p = ė + k1·e (Xu & Yao 2000, eq. 12), m/s
VELOCITY_MAX_M_S = 100.0  # v_max of a move
ACCEL_MAX_M_S2 = 1.0e4  # a_max of a move
OMEGA_MAX_RAD_S = 2.0 * math.pi * 1250.0  # sinusoid: the Nyquist frequency of a 2.5 kHz loop
TIME_MAX_S = 1.0e9  # timestamps and durations (~31 years)
PERIOD_MAX_S = 1.0  # loop period and jitter statistics
THETA_ABS_MAX = 1.0e12  # |θ̂_i| and its bounds, any unit

TELEMETRY_N_DEFAULT = 50  # samples per Telemetry message: 2.5 kHz / 50 = 50 msg/s, 20 ms latency
TELEMETRY_N_MAX = 250  # 10 msg/s at 2.5 kHz, 13.5 kB per message
THETA_MAX = 32  # θ entries in one Estimates message (the paper uses 10)
EXTENSIONS_MAX = 16  # specs in one LawExtensions (10 paper θ + 16 < THETA_MAX)
MOVES_MAX = 64  # moves in one MoveSequence
CONFIG_ENTRIES_MAX = 64  # entries in one ConfigReply
NAME_BYTES = 16  # θ names and units: NUL-padded ASCII
CONFIG_KEY_BYTES = 32  # config keys: NUL-padded ASCII
TEXT_BYTES_MAX = 200  # event / error text: UTF-8, length-prefixed
