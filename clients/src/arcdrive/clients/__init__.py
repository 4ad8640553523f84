"""arcdrive clients: the command line, remote clients, and the one place where the twin and the
controller are composed (``arcdrive.clients.compose``)."""
