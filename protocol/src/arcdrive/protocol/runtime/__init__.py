"""Runtime code shared above the wire format by the twin, the service and the clients.

Not the wire (that is the rest of ``arcdrive.protocol``), but what every process that speaks
it needs once: the telemetry recording formats (``recording``), TOML config reading
(``tomlfile``) and typed table reads (``table``), zenoh configs (``zenoh_settings``) and
opening a session (``zenoh_session``, the one module here that imports zenoh), and seeded
fault schedules (``faults``). The twin and the service both import it, never each other.
"""
