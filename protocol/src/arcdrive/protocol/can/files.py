"""Paths of the package data files: the DBC of the cyclic frames and the drive's EDS."""
from importlib import resources
from pathlib import Path


def dbc_path() -> Path:
    """arcdrive.dbc: SYNC, RPDO1, TPDO1 and EMCY of node 1, loadable by cantools."""
    return Path(str(resources.files(__package__).joinpath("arcdrive.dbc")))


def eds_path() -> Path:
    """arcdrive_drive.eds: the drive's object dictionary, loadable by canopen.import_od."""
    return Path(str(resources.files(__package__).joinpath("arcdrive_drive.eds")))
