"""IPOPT options a user passes (``OcpConfig.solver_options``, ``wave-ocp optimize
--ipopt-option``, ``[ocp] solver_options`` in a study): validated, recorded, and merged over
the package's defaults in one function that every solver is created with."""
from __future__ import annotations

import ast
import json
import copy
from pathlib import Path

import pytest

from wave_actuator_ocp.cli import main
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.ocp.config import OcpConfig
from wave_actuator_ocp.ocp.solver_options import check_solver_options, ipopt_options

ROOT = Path(__file__).resolve().parent.parent
PACKAGE_DIRS = ("wave_ocp", "models", "simulation", "ocp", "studies")
#: a fast consistent-variant case: Case 2, fixed speed, the paper's hydrodynamics
FAST = ["optimize", "--case", "2", "--intervals", "20", "--objective", "thrust",
        "--hydrodynamics", "paper", "--plate-force", "hull",
        "--tank", "quasi-steady"]  # one IPOPT solve (the whole tank's starts run several)


@pytest.mark.parametrize("option, field, allowed", [
    ("max_iterr=3", "ipopt-option[max_iterr]", "an IPOPT option"),
    ("ipopt.max_iterr=3", "ipopt-option[ipopt.max_iterr]", "IPOPT has none of this name"),
    ("tol=-1", "ipopt-option[tol]", "0 < tol <= +inf"),  # IPOPT's own range
    ("mu_strategy=fastest", "ipopt-option[mu_strategy]", "one of monotone, adaptive"),
    ("max_iter=many", "ipopt-option[max_iter]", "a number"),
    ("max_iter=nan", "ipopt-option[max_iter]", "finite number"),
    ("ipopt.output_file=/tmp/x", "ipopt-option[ipopt.output_file]", "touches no file"),
    ("max_iter", "ipopt-option", "NAME=VALUE"),
])
def test_a_bad_option_exits_2_in_one_line(option, field, allowed, tmp_path, capsys):
    """Before any solve and before the output directory exists."""
    rc = main([*FAST, "--ipopt-option", option, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert err.startswith(f"wave-ocp: error: {field}: must be") and allowed in err, err
    assert not (tmp_path / "o").exists()


def test_max_iter_is_honoured(tmp_path, capsys):
    """max_iter=3 through --ipopt-option wins over --max-iter: IPOPT stops after 3
    iterations, the status says so, the exit code is 1 (not converged) and failed.json
    records the option in its configuration."""
    out = tmp_path / "o"
    rc = main([*FAST, "--max-iter", "500", "--ipopt-option", "max_iter=3", "--out", str(out)])
    text = capsys.readouterr().out
    assert rc == 1
    assert "Maximum_Iterations_Exceeded (3 iterations" in text and "not converged" in text
    rec = json.loads((out / "failed.json").read_text())
    assert rec["status"] == "Maximum_Iterations_Exceeded" and rec["solver"]["iterations"] == 3
    assert rec["config"]["solver_options"] == {"ipopt.max_iter": 3}
    assert rec["config"]["max_iter"] == 500
    assert not (out / "schedule.csv").exists()


def test_the_config_validates_stores_and_compares():
    """Names are stored as ipopt.NAME, sorted; NAME and ipopt.NAME are one option; the
    options are read-only, hashable, JSON, copyable by reduction (as a process pool sends
    them), kept by with_() and part of equality."""
    cfg = OcpConfig(solver_options={"tol": 1e-6, "ipopt.mu_strategy": "monotone"})
    assert dict(cfg.solver_options) == {"ipopt.mu_strategy": "monotone", "ipopt.tol": 1e-6}
    assert json.loads(json.dumps(cfg.as_dict()))["solver_options"] == dict(cfg.solver_options)
    assert copy.deepcopy(cfg) == cfg and hash(cfg) == hash(cfg.with_())
    assert cfg.with_(intervals=40).solver_options == cfg.solver_options
    assert cfg != OcpConfig() and OcpConfig().solver_options == {}
    with pytest.raises(TypeError):
        cfg.solver_options["ipopt.tol"] = 1.0  # type: ignore[index]
    for bad, field in (({"max_iter": 3, "ipopt.max_iter": 4}, "solver_options[ipopt.max_iter]"),
                       ({"max_iter": True}, "solver_options[max_iter]"),
                       ({"ipopt.hsllib": "libhsl.so"}, "solver_options[ipopt.hsllib]"),
                       ({"print_level": 99}, "solver_options[print_level]"),
                       ([("max_iter", 3)], "solver_options")):
        with pytest.raises(InputError) as err:
            OcpConfig(solver_options=bad)
        assert err.value.field == field


def test_study_files_take_and_fingerprint_them():
    """[ocp] solver_options (also as TOML's dotted ipopt.NAME keys) reaches the config and the
    settings, so two studies that differ only there do not share results; a study without
    them keeps the settings (and fingerprint) it had before the key existed."""
    import tomllib

    from wave_actuator_ocp.studies.study import parse_study
    doc = tomllib.loads('[ocp]\nintervals = 20\nsolver_options = {max_iter = 50, '
                        'ipopt.mu_strategy = "monotone"}\n[[sea_states]]\ncase = 2\n')
    study = parse_study(doc)
    assert dict(study.config.solver_options) == {"ipopt.max_iter": 50,
                                                 "ipopt.mu_strategy": "monotone"}
    plain = parse_study({"ocp": {"intervals": 20}, "sea_states": [{"case": 2}]})
    assert "solver_options" not in plain.settings()
    assert study.settings()["solver_options"] == dict(study.config.solver_options)
    assert study.fingerprint() != plain.fingerprint()
    with pytest.raises(InputError) as err:
        parse_study({"ocp": {"solver_options": {"tol": 0}}, "sea_states": [{"case": 2}]})
    assert err.value.field == "ocp.solver_options[tol]"


def test_one_merge_user_over_site_over_defaults():
    """The package's defaults, then what the creating code sets, then the user's."""
    opts = ipopt_options(OcpConfig(solver_options={"max_iter": 3, "mu_strategy": "monotone"}),
                         max_iter=1000, tol=1e-8, expand=True)
    assert opts["ipopt.max_iter"] == 3 and opts["ipopt.mu_strategy"] == "monotone"
    assert opts["ipopt.tol"] == 1e-8 and opts["expand"] is True and opts["ipopt.sb"] == "yes"
    # without user options the horizon solvers get exactly the options they were created with
    # before the merge existed
    assert ipopt_options(expand=True, print_level=0, max_iter=500, tol=1e-8) == {
        "expand": True, "print_time": False, "error_on_fail": False, "ipopt.print_level": 0,
        "ipopt.sb": "yes", "ipopt.max_iter": 500, "ipopt.tol": 1e-8,
        "ipopt.mu_strategy": "adaptive"}
    assert check_solver_options({"ipopt": {"max_iter": 7}}) == {"ipopt.max_iter": 7}


def test_no_ipopt_option_is_set_outside_the_merge():
    """No ``"ipopt.NAME"`` literal outside ocp/solver_options.py and ``casadi.nlpsol`` only in
    ocp/ipopt_stop.py (and the validation probe of ocp/solver_options.py, on a one-variable
    problem): every solver gets its options from :func:`ipopt_options`."""
    found = []
    for folder in PACKAGE_DIRS:
        for f in sorted((ROOT / folder).glob("*.py")):
            rel = f.relative_to(ROOT).as_posix()
            tree = ast.parse(f.read_text("utf-8"))
            doc_nodes = {id(n.body[0].value) for n in ast.walk(tree)
                         if isinstance(n, (ast.Module, ast.FunctionDef, ast.ClassDef))
                         and n.body and isinstance(n.body[0], ast.Expr)}
            for node in ast.walk(tree):
                if rel != "ocp/solver_options.py" and isinstance(node, ast.Constant) \
                        and isinstance(node.value, str) and id(node) not in doc_nodes \
                        and node.value.startswith("ipopt."):
                    found.append(f"{rel}:{node.lineno}: {node.value}")
                if rel not in ("ocp/ipopt_stop.py", "ocp/solver_options.py") \
                        and isinstance(node, ast.Attribute) \
                        and node.attr == "nlpsol" and ast.unparse(node.value) in ("ca", "casadi"):
                    found.append(f"{rel}:{node.lineno}: casadi.nlpsol")
    assert found == [], found


def test_a_converged_schedule_records_them(tmp_path, capsys):
    """A solve that converges with user options names them in schedule.json's ``solver``
    block, and the schedule still reads back (the block is open to this key)."""
    from wave_actuator_ocp.ocp.schedule_io import read_schedule
    out = tmp_path / "o"
    rc = main([*FAST, "--ipopt-option", "mu_strategy=monotone", "--out", str(out)])
    assert rc == 0, capsys.readouterr().out
    data = json.loads((out / "schedule.json").read_text())
    assert data["solver"]["ipopt_options"] == {"ipopt.mu_strategy": "monotone"}
    assert data["solver"]["status"] == "Solve_Succeeded"
    read_schedule(out)
