"""Network front-ends of the twin: a zenoh node on the drive command/feedback keys and a
virtual CiA 402 drive on a CAN bus. Both wrap ``VirtualDrive`` (sans-IO) around a Stage."""
from arcdrive.twin.node.drive import VirtualDrive

__all__ = ["VirtualDrive"]
