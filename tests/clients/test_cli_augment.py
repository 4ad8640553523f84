"""arcdrive augment reads an analysis or a TOML file, and says what is wrong with a bad one."""
import json

import pytest

from arcdrive.clients.cli import main
from arcdrive.clients.commands.augment import read_specs
from arcdrive.protocol import samples
from arcdrive.protocol.extensions_toml import to_dicts, to_toml


def test_reads_the_analysis_json_and_the_toml_form_alike(tmp_path):
    specs = samples.law_extensions().specs
    (tmp_path / "a.json").write_text(json.dumps({"effects": [], "law_extensions": to_dicts(specs)}))
    (tmp_path / "a.toml").write_text(to_toml(specs))
    assert read_specs(str(tmp_path / "a.json")) == specs == read_specs(str(tmp_path / "a.toml"))


@pytest.mark.parametrize("content, words", [
    ('{"effects": []}', "holds no law_extensions"),
    ("not json", "is not JSON"),
    ('{"law_extensions": [{"kind": "cogging"}]}', "accepted keys"),
])
def test_a_bad_file_is_refused_before_anything_is_sent(tmp_path, capsys, content, words):
    path = tmp_path / "analysis.json"
    path.write_text(content)
    assert main(["augment", str(path), "--timeout-s", "0.1"]) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err
