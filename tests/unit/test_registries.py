"""Registries resolve a name that is not registered as a plug-in module: one file added to
the package, no entry anywhere, and params accept the name."""

from __future__ import annotations

import json
import sys

import pytest

from advcomm.registries import LazyRegistry


@pytest.fixture
def plugins(tmp_path, monkeypatch):
    package = tmp_path / "plugpkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "loud.py").write_text("class Detector:\n    name = 'loud'\n")
    # defines no Detector of its own: importing one does not make it a plug-in
    (package / "helpers.py").write_text("from plugpkg.loud import Detector\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    return LazyRegistry("detector", {"zscore": "json:loads"}, "plugpkg", "Detector")


def test_a_plugin_module_is_found_by_its_name_and_imported_only_when_looked_up(plugins):
    assert "loud" in plugins
    assert "plugpkg.loud" not in sys.modules  # validating the name imports nothing
    assert plugins["loud"].name == "loud"
    assert "loud" in list(plugins)  # registered once found


def test_modules_without_their_own_class_and_bad_names_are_not_plugins(plugins):
    for name in ("absent", "../loud", "loud.py"):
        assert name not in plugins
    with pytest.raises(KeyError):
        plugins["absent"]
    with pytest.raises(KeyError, match=r"plugpkg\.helpers defines no Detector of its own"):
        plugins["helpers"]
    with pytest.raises(ValueError, match=r"unknown detector 'absent'; known: zscore"):
        plugins.require("absent")


def test_registered_entries_still_resolve_lazily(plugins):
    assert plugins["zscore"] is json.loads


@pytest.mark.parametrize("name", ["discovery", "vip"])
def test_a_built_in_scenarios_card_is_the_one_its_class_inherits(name):
    """Params validation reads the card; the environment is built from the class: both
    must hold the same Config and names."""
    from advcomm.scenarios import scenario_card, scenario_class

    card, cls = scenario_card(name), scenario_class(name)
    assert issubclass(cls, card)
    assert (cls.Config, cls.name, cls.adversary_template) == (
        card.Config,
        name,
        card.adversary_template,
    )


def test_a_scenario_without_a_card_is_its_own_card():
    from advcomm.registries import SCENARIOS
    from advcomm.scenarios import scenario_card

    discovery = SCENARIOS["discovery"]
    SCENARIOS["twin"] = discovery
    try:
        assert scenario_card("twin") is discovery
    finally:
        SCENARIOS.pop("twin")
