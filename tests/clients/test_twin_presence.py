"""One drive token per axis, seen from both ends: a twin that can see another
drive's token refuses to start naming its holder, and the daemon, which every twin connects
to, counts the drive tokens and faults the axis DUPLICATE_DRIVE while there are two (zenoh
peers do not forward liveliness queries for one another, so on a peer network only the daemon
sees both). Twin and daemon share only the key expressions of ``arcdrive.protocol.keys``."""
from __future__ import annotations

import time

import pytest
from zenoh_peer import peer_session, until

from arcdrive.protocol import keys
from arcdrive.protocol.enums import Fault
from arcdrive.protocol.errors import ConfigError
from arcdrive.service.daemon.ownership import Ownership
from arcdrive.twin.node.claim import DriveClaim


class _Link:
    """What the ownership watch drives of a zenoh drive link: whose feedback it takes."""

    def __init__(self):
        self.holders = []

    def accept_only(self, holder):
        self.holders.append(holder)


def test_a_twin_that_sees_another_drive_on_its_axis_refuses_to_start(endpoint):
    first, second = peer_session(listen=[endpoint]), None
    try:
        claim = DriveClaim(first, "x")
        second = peer_session(connect=[endpoint])
        with pytest.raises(ConfigError, match="another drive already holds axis 'x'") as err:
            DriveClaim(second, "x")
        assert keys.describe_holder(claim.holder) in str(err.value)   # host, pid, session
        DriveClaim(second, "y").close()    # another axis is another drive's business
        claim.close()                      # the first one gone, its token goes with it
        assert until(lambda: not [r for r in second.liveliness().get(
            keys.key_owner("x", "drive"), timeout=0.3) if r.ok])
        DriveClaim(second, "x").close()
    finally:
        for s in (second, first):
            if s is not None:
                s.close()


def test_the_daemon_faults_an_axis_with_two_drives_and_takes_only_the_holders_feedback(endpoint):
    hub = peer_session(listen=[endpoint])
    twins = [peer_session(connect=[endpoint]) for _ in range(2)]
    owner = Ownership(hub, ["x"])
    link, faults = _Link(), []
    try:
        owner.watch_drive("x", link, faults.append)
        first = DriveClaim(twins[0], "x", look_s=0.2)
        assert until(lambda: owner.drives("x") == 1)
        assert until(lambda: link.holders[-1] == first.attachment)   # its feedback only
        second = DriveClaim(twins[1], "x", look_s=0.2)   # peers: it cannot see the first
        assert until(lambda: owner.drives("x") == 2)
        assert until(lambda: bool(faults))
        assert link.holders[-1] is None                  # two streams: neither is taken
        assert faults[0].fault is Fault.DUPLICATE_DRIVE
        assert keys.describe_holder(second.holder) in faults[0].text
        assert owner.duplicates["x"] == 1
        second.close()
        assert until(lambda: owner.drives("x") == 1)
        assert until(lambda: link.holders[-1] == first.attachment)
        n = len(faults)
        time.sleep(0.2)                                  # REASSERT_S: no fault while one holds
        assert len(faults) == n
        first.close()
    finally:
        owner.close()
        for s in twins + [hub]:
            s.close()
