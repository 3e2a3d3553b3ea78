"""master/commands/run.py: what ``exocosim run`` loads for a run without figures."""

from __future__ import annotations

import subprocess
import sys

from tests.master.conftest import two_mass


def test_a_run_with_a_table_input_does_not_load_pandas(write_scenario, tmp_path):
    # pandas takes a large share of a short run's time to load; the run reads its tables and
    # writes its results through Arrow instead.
    (tmp_path / "f.csv").write_text("time,F[1],F[2],F[3]\n0,0,0,0\n1,1,2,1\n")
    data = two_mass(stop=0.02, tables={"push": {"file": "f.csv", "connect": {"F": "b.F"}}})
    data["connections"] = [c for c in data["connections"] if not c.endswith("b.F")]
    data["power_bonds"] = data["power_bonds"][:1]
    scenario = write_scenario(data)
    code = ("import sys; from master import cli;"
            f"code = cli.main(['run', {str(scenario)!r}, '--no-figures', '--quiet', '--out', "
            f"{str(tmp_path / 'out')!r}]);"
            "print(code, 'pandas' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.splitlines()[-1] == "0 False"
    assert (tmp_path / "out" / "scenario.csv").is_file()
