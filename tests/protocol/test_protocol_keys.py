"""One key table; axis names validated; several axes never collide."""
import pytest

from arcdrive.protocol import keys
from arcdrive.protocol.enums import MessageType
from arcdrive.protocol.errors import ConfigError
from arcdrive.protocol.payloads import CODECS


def test_every_key_function_matches_the_table():
    shortcuts = 0
    for name, spec in keys.KEYS.items():
        if hasattr(keys, f"key_{name}"):           # a shortcut exists only where code uses it
            assert getattr(keys, f"key_{name}")("x") == f"arcdrive/x/{spec.suffix}"
            shortcuts += 1
        assert keys.key(name, "x") == f"arcdrive/x/{spec.suffix}"
        assert keys.parse(keys.key(name, "lab-2_y")) == ("lab-2_y", name)
    assert shortcuts >= 5


def test_every_message_type_has_a_key():
    carried = set()
    for spec in keys.KEYS.values():
        carried |= spec.types | spec.replies
    # Heartbeat stays in schema version 2 (decoded, golden vectors) but no key carries it
    assert carried == set(CODECS) - {MessageType.HEARTBEAT}
    assert MessageType.ERROR_REPLY in keys.KEYS["query"].replies


def test_axes_do_not_collide():
    all_keys = [keys.key(n, a) for a in ("x", "y") for n in keys.KEYS]
    assert len(set(all_keys)) == len(all_keys)


@pytest.mark.parametrize("axis", ["", "X", "a/b", "*", "a" * 33, "é", None, "**"])
def test_bad_axis_names(axis):
    with pytest.raises(ConfigError, match="a-z, 0-9"):
        keys.key_telemetry(axis)


def test_wildcard_and_bad_keys():
    assert keys.wildcard("telemetry") == "arcdrive/*/telemetry"
    with pytest.raises(ConfigError, match="known"):
        keys.key("nope", "x")
    for bad in ("arcdrive/x/nope", "other/x/telemetry", "arcdrive/X/telemetry", "arcdrive"):
        with pytest.raises(ConfigError, match="not an arcdrive key"):
            keys.parse(bad)
