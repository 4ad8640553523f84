"""The protocol distribution is the wire alone: every module of ``arcdrive.protocol`` imports with
nothing but the standard library beside it, so a tool in another process (or language binding)
can take the messages and codecs without zenoh, numpy or the runtime of ``arcdrive.runtime``."""
import subprocess
import sys

# Run in a fresh interpreter: any import outside the standard library and arcdrive.protocol
# raises there, so a module that reaches for zenoh (or for arcdrive.runtime) fails the test.
PROBE = r"""
import importlib, importlib.abc, pkgutil, sys
ALLOWED = set(sys.stdlib_module_names) | {"arcdrive"}
class Refuse(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        top = name.split(".")[0]
        if top not in ALLOWED or (top == "arcdrive" and name not in ("arcdrive",)
                                  and not name.startswith("arcdrive.protocol")):
            raise ImportError(f"arcdrive.protocol imported {name}")
        return None
sys.meta_path.insert(0, Refuse())
import arcdrive.protocol as p
names = [m.name for m in pkgutil.walk_packages(p.__path__, "arcdrive.protocol.")]
for n in names:
    importlib.import_module(n)
print(len(names))
"""


def test_every_protocol_module_imports_with_the_standard_library_alone():
    run = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr[-2000:]
    assert int(run.stdout.strip()) >= 20        # the walk found the package's modules


def test_the_probe_refuses_what_the_protocol_must_not_import():
    """The same probe fails a module that imports zenoh: the check above can fail."""
    probe = PROBE.replace("import arcdrive.protocol as p", "import arcdrive.protocol as p\nimport zenoh")
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=60)
    assert run.returncode != 0 and "arcdrive.protocol imported zenoh" in run.stderr
