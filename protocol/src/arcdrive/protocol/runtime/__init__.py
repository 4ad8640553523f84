"""Runtime code shared above the wire format by the twin, the service and the clients.

Not the wire (that is the rest of ``arcdrive.protocol``), but what every process that speaks
it needs once: the telemetry recording formats (``recording``), TOML config reading
(``tomlfile``) and typed table reads (``table``), zenoh configs (``zenoh_settings``) and
opening a session (``zenoh_session``, the one module here that imports zenoh), seeded fault
schedules (``faults``), and SIGTERM/SIGINT as a stop request taken without a lock
(``stop_signals``). The twin and the service both import it, never each other.
"""
