"""scripts/link_python (run by make run/test) makes /usr/bin/python3 import liquefy from any
folder without PYTHONPATH: the .pth it writes into the user site-packages (here a temporary
PYTHONUSERBASE) names this checkout's python/ folder; --remove takes it away."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_user_site_pth_imports_liquefy_from_anywhere(tmp_path):
    environment = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    environment["PYTHONUSERBASE"] = str(tmp_path / "userbase")
    environment["LIQUEFY_PYTHON"] = sys.executable
    environment.pop("LIQUEFY_NO_PTH", None)
    probe = [sys.executable, "-c", "import liquefy, liquefy_plot; print(liquefy.__file__)"]
    before = subprocess.run(probe, capture_output=True, text=True, env=environment, cwd=tmp_path)
    assert before.returncode != 0, "liquefy importable before the link: the test proves nothing"
    done = subprocess.run(["bash", str(ROOT / "scripts" / "link_python")], capture_output=True,
                          text=True, env=environment)
    assert done.returncode == 0, done.stdout + done.stderr
    after = subprocess.run(probe, capture_output=True, text=True, env=environment, cwd=tmp_path)
    assert after.returncode == 0, after.stdout + after.stderr
    assert Path(after.stdout.strip()).is_relative_to(ROOT / "python")
    again = subprocess.run(["bash", str(ROOT / "scripts" / "link_python")], capture_output=True,
                           text=True, env=environment)
    assert again.returncode == 0 and again.stdout == "", "a second run changes nothing"
    subprocess.run(["bash", str(ROOT / "scripts" / "link_python"), "--remove"], check=True,
                   env=environment)
    gone = subprocess.run(probe, capture_output=True, text=True, env=environment, cwd=tmp_path)
    assert gone.returncode != 0
