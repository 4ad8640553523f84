"""One reader for every config file: path or mapping in, dict out, one ConfigError otherwise."""
import pytest

from arcdrive.protocol.errors import ConfigError
from arcdrive.runtime.tomlfile import parse_toml, read_toml


def test_path_and_mapping(tmp_path):
    f = tmp_path / "a.toml"
    f.write_text('[loop]\nperiod_s = 0.0004\n')
    assert read_toml(f, "config") == {"loop": {"period_s": 0.0004}}
    given = {"loop": {}}
    copy = read_toml(given, "config")
    assert copy == given and copy is not given


def test_errors_name_the_file_and_what_to_give(tmp_path):
    with pytest.raises(ConfigError, match=r"daemon config .*absent\.toml: No such file.*readable TOML"):
        read_toml(tmp_path / "absent.toml", "daemon config")
    bad = tmp_path / "bad.toml"
    bad.write_text("[loop\n")
    with pytest.raises(ConfigError, match=r"bad\.toml is not valid TOML"):
        read_toml(bad, "daemon config")
    with pytest.raises(ConfigError, match="model x is not valid TOML"):
        parse_toml("a = ", "model x")
