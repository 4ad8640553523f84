"""Runtime code shared above the wire format by the twin, the service and the clients.

Not the wire (that is the rest of ``arcdrive.protocol``), but what every process that speaks
it needs once: the telemetry recording formats (``recording``), TOML config reading
(``tomlfile``), zenoh configs and sessions (``zenoh_settings``, ``sessions``) and seeded
fault plans (``faultplan``). The twin and the service both import it, never each other.
"""
