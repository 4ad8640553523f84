"""Shell completion (argcomplete): the shell's request, as bash sends it, answered by the
``arcdrive`` process with the commands, then the options of the command typed."""
from __future__ import annotations

import subprocess

import pytest

from cli_rig import ARCDRIVE, cli_env


def _complete(line: str, tmp_path) -> list[str]:
    out = tmp_path / "words.txt"
    env = cli_env() | {"_ARGCOMPLETE": "1", "COMP_LINE": line, "COMP_POINT": str(len(line)),
                       "_ARGCOMPLETE_STDOUT_FILENAME": str(out)}
    done = subprocess.run([ARCDRIVE], env=env, capture_output=True, text=True, timeout=60,
                          stdin=subprocess.DEVNULL)
    assert done.returncode == 0, done.stderr
    return sorted(w.strip() for w in out.read_text().split("\v") if w.strip())


@pytest.mark.parametrize("line, words", [
    ("arcdrive mo", ["monitor", "monitor-snapshot", "move"]),
    ("arcdrive a", ["analyze", "augment", "axes"]),
    ("arcdrive move ", ["--help", "-h", "p2p", "sine"]),
    ("arcdrive move p2p --v", ["--vmax"]),
    ("arcdrive analyze run.csv --se", ["--segment"]),
])
def test_the_shell_gets_commands_then_the_options_of_the_command_typed(tmp_path, line, words):
    assert _complete(line, tmp_path) == words


def test_help_says_how_to_turn_completion_on():
    done = subprocess.run([ARCDRIVE, "--help"], env=cli_env(), capture_output=True, text=True,
                          timeout=60)
    assert 'eval "$(register-python-argcomplete arcdrive)"' in done.stdout
