"""The scripts' shared --env-kwarg parsing (hexapod_env.cli)."""

import argparse

import pytest

from hexapod_env.cli import parse_env_kwarg


def test_values_are_read_as_yaml():
    parser = argparse.ArgumentParser()
    assert parse_env_kwarg("payload_kg=12", parser) == ("payload_kg", 12)
    assert parse_env_kwarg("terrain=rough", parser) == ("terrain", "rough")
    assert parse_env_kwarg("payload_range=[0, 2]", parser) == ("payload_range", [0, 2])
    assert parse_env_kwarg("a=b=c", parser) == ("a", "b=c")


@pytest.mark.parametrize(
    "item, match", [("nokey", "needs KEY=VALUE"), ("=1", "needs KEY=VALUE"), ("x=[1", "not a YAML")]
)
def test_bad_items_are_argparse_errors_naming_them(item, match, capsys):
    with pytest.raises(SystemExit) as exit_info:
        parse_env_kwarg(item, argparse.ArgumentParser())
    assert exit_info.value.code == 2
    assert match in capsys.readouterr().err


def test_a_missing_extra_is_named_with_its_install_line(capsys):
    import argparse

    from hexapod_env.cli import EXTRAS, require_extra

    parser = argparse.ArgumentParser(prog="x")
    with pytest.raises(SystemExit) as info:
        require_extra(parser, "sweep", ("no_such_module_here",))
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "needs the 'sweep' extra (no_such_module_here not installed)" in err
    assert 'pip install "hexapod_env[sweep]"' in err
    require_extra(parser, "sweep", ("json",))  # present: nothing happens
    assert set(EXTRAS) == {"sweep", "video", "clients"}


@pytest.mark.parametrize(
    ("module", "argv", "extra"),
    [
        ("hexapod_env.train.sweep", ["--config", "x.yaml", "--out", "o"], "sweep"),
        ("hexapod_env.train.tune_baselines", ["--out", "o"], "sweep"),
        ("hexapod_env.eval.aggregate", ["sweep_folder"], "sweep"),
        ("hexapod_env.eval.studies.law_study", ["--out", "o"], "sweep"),
        ("hexapod_env.eval.studies.render_walk", ["--out", "o"], "video"),
    ],
)
def test_a_command_that_needs_an_extra_says_so_before_any_work(
    module, argv, extra, monkeypatch, tmp_path, capsys
):
    import importlib

    import hexapod_env.cli

    monkeypatch.setattr(hexapod_env.cli, "missing_modules", lambda modules: list(modules))
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as info:
        importlib.import_module(module).main(argv)
    assert info.value.code == 2
    assert f"needs the {extra!r} extra" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())  # nothing written
