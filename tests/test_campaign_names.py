"""Campaign names: ASCII file names that are not a records folder's own (report/, tables/); a folder of a
records directory named otherwise is not read as a campaign, and the commands reading records say so."""

from __future__ import annotations

import shutil

import pytest
from click.testing import CliRunner

from dustcampaign.cli import main
from dustcampaign.store.records import Records
from dustcampaign.store.store import Store, campaign_name_problem
from dustcampaign.testing import committed_run


@pytest.mark.parametrize("name", ["report", "tables"])
def test_the_names_of_a_records_folders_own_folders_are_refused(name):
    assert campaign_name_problem(name) == (f"{name!r} is not a campaign name: a records folder keeps its own "
                                           f"{'report figures' if name == 'report' else 'tables'} in "
                                           f"RECORDS/{name}/; choose another name")


def test_a_name_beyond_ascii_is_told_so():
    assert "use ASCII letters (A-Z, a-z), digits" in campaign_name_problem("Kollision_ä")


def test_a_records_folder_named_as_no_campaign_is_not_read_and_the_commands_say_so(tmp_path):
    store = Store(tmp_path / "store")
    ids = [committed_run(store, seed=seed) for seed in range(2)]
    store.record_campaign("synthetic", ids, "name: synthetic\n", tmp_path / "synthetic.yaml")
    records_dir = tmp_path / "results"
    assert CliRunner().invoke(main, ["export", str(store.root), "--to", str(records_dir)]).exit_code == 0
    shutil.copytree(records_dir / "synthetic", records_dir / "my camp (1)")
    assert Records(records_dir).campaign_names() == ["synthetic"]
    assert Records(records_dir).misnamed() == {"my camp (1)": campaign_name_problem("my camp (1)")}
    for command in (["status", "--store", str(tmp_path / "none")], ["table"]):
        result = CliRunner().invoke(main, [*command, "--records", str(records_dir)])
        assert result.exit_code == 0, result.output
        assert (f"warning: {records_dir / 'my camp (1)'}: 'my camp (1)' is not a campaign name: use ASCII letters"
                in result.output)
