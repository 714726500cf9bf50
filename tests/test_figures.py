"""The figures command in quick mode writes every figure of every family."""

from lctgames.figures import FAMILIES


def test_quick_figures_write_every_expected_file(tmp_path, cli):
    code, out, err = cli("figures", "--out", tmp_path, "--quick")
    assert code == 0, err
    for family in FAMILIES:
        assert f"{family}:" in err
    files = sorted(p.name for p in tmp_path.iterdir())
    # every family writes at least one figure, each as PDF and PNG
    stems = {p.rsplit(".", 1)[0] for p in files}
    for stem in stems:
        for ext in ("pdf", "png"):
            path = tmp_path / f"{stem}.{ext}"
            assert path.exists() and path.stat().st_size > 1000, path
    assert set(FAMILIES) <= {s.split("__")[0] for s in stems} | stems
    assert not [p for p in files if p.endswith(".tmp")]


def test_unknown_family_is_a_usage_error(tmp_path, cli):
    code, _, err = cli("figures", "--out", tmp_path, "--only", "nope")
    assert code == 2 and "invalid choice" in err
