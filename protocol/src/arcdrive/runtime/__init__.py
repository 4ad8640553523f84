"""The runtime every arcdrive process shares, above the wire format of ``arcdrive.protocol``.

Shipped by the protocol distribution under its ``runtime`` extra (which declares zenoh), so that
``arcdrive.protocol`` itself stays the wire alone, standard library only. Here: the telemetry
recording formats (``recording``), TOML config reading (``tomlfile``), typed table reads
(``table``) and config keys read and rendered from their declarations (``settings``), zenoh configs (``zenoh_settings``) and opening a session (``zenoh_session``),
connection refusals explained (``refusal``), thread scheduling and CPU placement
(``realtime``), seeded fault schedules (``faults``), and SIGTERM/SIGINT as a stop request taken
without a lock (``stop_signals``). The twin and the service both import it, never each other.
"""
