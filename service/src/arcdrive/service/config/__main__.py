"""``python -m arcdrive.service.config``: print the reference of every declared config key."""
from arcdrive.service.config.schema import TABLES
from arcdrive.service.config.settings import reference

print(reference(TABLES))
