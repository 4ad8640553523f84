"""Runtime code shared above the wire format by the twin, the service and the clients.

Not the wire (that is the rest of ``arcdrive.protocol``), but what every process that speaks
it needs once: the telemetry recording formats (``recording``), TOML config reading
(``tomlfile``) and zenoh configs (``zenoh_settings``). The twin and the service both import
it, never each other. Still to come here (issue 13): opening zenoh sessions, seeded fault
plans and deadline schedules, each written today in more than one package.
"""
