"""The daemon's drive watch and the twin's claim, started 50 times in each order on real zenoh
sessions: whichever comes first, the link ends up taking the holder's feedback. A watch that
closed the link (``accept_only(None)``) after declaring its subscriber would undo a first
callback, from zenoh's thread, that may already have opened it for the twin: the axis would
then stay NOT_READY with every frame counted foreign. Also: owner tokens whose key is not the
literal axis (a wildcard) are ignored by the daemon and by a starting twin."""
from __future__ import annotations

import time

import pytest
from zenoh_peer import peer_session, until

from arcdrive.service.daemon.ownership import Ownership
from arcdrive.twin.node.claim import DriveClaim

RUNS = 50
BUDGET_S = 60.0                  # both orders together; a run takes ~0.1 s on a quiet machine


class _Link:
    """What the watch drives of a zenoh link: whose feedback it takes (the last call wins)."""

    def __init__(self):
        self.holders = []

    def accept_only(self, holder):
        self.holders.append(holder)


@pytest.fixture
def pair(endpoint):
    hub = peer_session(listen=[endpoint])
    twin = peer_session(connect=[endpoint])
    try:
        yield hub, twin
    finally:
        twin.close()
        hub.close()


@pytest.mark.parametrize("twin_first", [True, False], ids=["twin-first", "daemon-first"])
def test_the_link_takes_the_holder_whichever_starts_first(pair, twin_first):
    hub, twin = pair
    deadline = time.monotonic() + BUDGET_S / 2
    failed = []
    for run in range(RUNS):
        assert time.monotonic() < deadline, f"{run} of {RUNS} runs within {BUDGET_S / 2} s"
        axis = f"r{run}"                 # a fresh axis: no token of an earlier run can answer
        owner, link, claim = Ownership(hub, [axis]), _Link(), None
        try:
            if twin_first:
                claim = DriveClaim(twin, axis, look_s=0.1)
                assert until(lambda: bool(list(hub.liveliness().get(
                    f"arcdrive/{axis}/owner/drive/*", timeout=0.5))), 2.0)
            owner.watch_drive(axis, link, lambda fault: None)
            if claim is None:
                claim = DriveClaim(twin, axis, look_s=0.1)
            until(lambda: owner.drives(axis) == 1 and link.holders[-1] == claim.attachment, 2.0)
            time.sleep(0.02)             # a late accept_only(None) would land by now
            if link.holders[-1] != claim.attachment:
                failed.append((run, link.holders))
        finally:
            owner.close()
            if claim is not None:
                claim.close()
    assert not failed, f"{len(failed)} of {RUNS} runs left the link closed: {failed[:3]}"


def test_a_wildcard_owner_token_claims_no_axis(pair):
    hub, other = pair
    wild = [other.liveliness().declare_token(k) for k in (
        "arcdrive/*/owner/drive/wild-twin", "arcdrive/**", "arcdrive/*/owner/daemon/wild-daemon")]
    owners, faults = [], []
    try:
        assert until(lambda: len(list(hub.liveliness().get("arcdrive/x/owner/**",
                                                            timeout=0.5))) == 3, 3.0)
        for axis in ("x", "y"):
            owner = Ownership(hub, [axis])
            owners.append(owner)
            owner.claim(timeout_s=0.3)                 # no daemon token blocks the start
            owner.watch_drive(axis, _Link(), faults.append)
        assert until(lambda: all(o.ignored[o.axes[0]] == 2 for o in owners), 3.0), \
            [o.ignored for o in owners]                # 2 of the 3 match the drive watch
        time.sleep(0.2)                                # REASSERT_S × 4: a conflict would show
        assert [o.drives(o.axes[0]) for o in owners] == [0, 0] and faults == []
        DriveClaim(other, "x", look_s=0.3).close()     # nor does it stop a twin's start
    finally:
        for o in owners:
            o.close()
        for t in wild:
            t.undeclare()
