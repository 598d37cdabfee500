"""The command line: exit codes and what each command prints or writes."""

from __future__ import annotations

from conftest import two_mass_spec

from cosim.cli.main import main


def test_check_ok_and_bad(fixture_fmus, write_spec, capsys):
    good = write_spec(two_mass_spec(fixture_fmus), "good.yaml")
    assert main(["check", str(good)]) == 0
    out = capsys.readouterr().out
    assert "stage 1: a every 0.001 s" in out and "ok: no problems found" in out
    spec = two_mass_spec(fixture_fmus)
    spec["connections"] += ["a.nope -> b.x1"]
    spec["components"]["b"]["interval"] = 0.0015
    assert main(["check", str(write_spec(spec, "bad.yaml"))]) == 1
    err = capsys.readouterr().err
    assert "2 problems" in err and "has no variable 'nope'" in err and "interval" in err


def test_run_info_graph(fixture_fmus, write_spec, tmp_path, capsys):
    spec = write_spec(two_mass_spec(fixture_fmus, stop=0.2))
    out = tmp_path / "r.csv"
    assert main(["run", str(spec), "--out", str(out), "--set", "a.k=150", "--seed", "3"]) == 0
    assert "200 steps of 0.001 s" in capsys.readouterr().out
    assert out.read_text().startswith("time,a.x,a.v,b.x,b.v,b.F_c\n")
    assert "k: 150" in out.with_suffix(".yaml").read_text()
    assert main(["info", str(fixture_fmus["osc_mass_b"])]) == 0
    info = capsys.readouterr().out
    assert "F_c" in info and "x1 v1" in info and "N/m" in info
    assert main(["info", str(spec)]) == 0
    assert "b.F_c -> a.F_c" in capsys.readouterr().out
    assert main(["graph", str(spec), "--out", str(tmp_path / "g.dot")]) == 0
    dot = (tmp_path / "g.dot").read_text()
    assert '"b" -> "a" [label="F_c -> F_c"]' in dot
    assert main(["graph", str(spec), "--out", str(tmp_path / "g.png")]) == 0
    assert (tmp_path / "g.png").read_bytes()[:4] == b"\x89PNG"
    assert main(["run", str(tmp_path / "missing.yaml")]) == 1
