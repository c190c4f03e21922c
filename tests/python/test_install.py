"""`pip install .` works offline with Debian's packages: a fresh environment that sees the
system site-packages (numpy), no build isolation (Debian's setuptools and wheel), no index;
the installed package then runs a test from outside the repository."""

import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_pip_install_into_a_fresh_environment(tmp_path):
    env_dir = tmp_path / "env"
    venv.EnvBuilder(system_site_packages=True, with_pip=True).create(env_dir)
    python = env_dir / "bin" / "python"
    environment = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    environment["LIQUEFY_PREBUILT"] = "1"  # the module this build wrote; no second CMake build
    environment["PIP_NO_INDEX"] = "1"
    # The user site may hold the checkout's liquefy.pth (scripts/link_python): the installed
    # copy must be the one imported.
    environment["PYTHONNOUSERSITE"] = "1"
    done = subprocess.run([str(python), "-m", "pip", "install", "--no-build-isolation",
                           "--no-index", "--quiet", str(ROOT)],
                          capture_output=True, text=True, env=environment, cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    check = ("import liquefy, pathlib; "
             "assert 'site-packages' in pathlib.Path(liquefy.__file__).parts, liquefy.__file__; "
             "m = liquefy.Material('linear_elastic', bulk_modulus_mpa=80, shear_modulus_mpa=45); "
             "s = m.initial_state(100, 0.6); s2, sigma, t = m.update(s, [1e-4, 0, 0, 0, 0, 0]); "
             "print(round(sigma[0] - 100, 6))")
    done = subprocess.run([str(python), "-c", check], capture_output=True, text=True,
                          env=environment, cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    # Uniaxial strain: Δσ_xx = (K + 4G/3) Δε = 140 MPa × 1e-4 = 14 kPa.
    assert float(done.stdout) == 14.0
