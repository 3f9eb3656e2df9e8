"""``--flavour python|native`` of run, export-ssp and the campaigns picks --fmus or --fmus/native."""

import json
import zipfile

import numpy as np
import pandas as pd
import pytest

from orthoglide.cli import main
from orthoglide.simulation.flavours import flavour_dir, other_flavour


def test_flavour_dir():
    assert flavour_dir("fmus", "python") == "fmus" and flavour_dir("fmus", "native") == "fmus/native"
    assert other_flavour("python") == "native" and other_flavour("native") == "python"
    with pytest.raises(ValueError, match="flavour = 'rust'; allowed: python, native"):
        flavour_dir("fmus", "rust")


def test_run_with_each_flavour_gives_the_same_samples(fmu_dir, native_fmu_dir, tmp_path):
    results = {}
    for flavour in ("python", "native"):
        out = tmp_path / f"{flavour}.csv"
        assert main(["run", "--controller", "rgpc", "--max-acceleration", "5", "--stop-time", "0.3",
                     "--fmus", str(fmu_dir), "--flavour", flavour, "--out", str(out)]) == 0
        side = json.loads((tmp_path / f"{flavour}.csv.json").read_text())
        paths = {c["path"] for c in side["fmus"].values()}
        assert all(("/native/" in p) == (flavour == "native") for p in paths), paths
        results[flavour] = pd.read_csv(out)
    assert np.array_equal(results["python"].to_numpy(), results["native"].to_numpy())


def test_export_ssp_packs_the_chosen_flavour(fmu_dir, native_fmu_dir, tmp_path):
    ssp = tmp_path / "native.ssp"
    assert main(["export-ssp", "--flavour", "native", "--fmus", str(fmu_dir), "--stop-time", "0.1",
                 "--out", str(ssp)]) == 0
    with zipfile.ZipFile(ssp) as archive:
        fmus = [n for n in archive.namelist() if n.endswith(".fmu")]
        assert len(fmus) == 3
        for name in fmus:
            with zipfile.ZipFile(archive.open(name)) as fmu:
                files = fmu.namelist()
                assert any(f.startswith("binaries/linux64/") and f.endswith(".so") for f in files)
                assert any(f.startswith("sources/") for f in files), name  # native: C sources, no Python


def test_unknown_flavour_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["run", "--flavour", "rust", "--out", "x.csv"])
    assert exit_info.value.code == 2
    assert "invalid choice: 'rust'" in capsys.readouterr().err
