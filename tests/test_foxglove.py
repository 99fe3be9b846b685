"""utilitor's MCAP log opened in Foxglove Studio itself (1.48.0, its web build from npm, in
Chromium through Playwright): every channel is read with its schema and every message counted,
the app reports no problem with the file or the layout, and the layout's panels find their data.

``python tests/test_foxglove.py`` redraws docs/images/foxglove-errand.png.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, _cli, chromium
from foxglove_studio import opened, seek, topics
from mcap.reader import make_reader

#: The errand past its switch to `recharge` (t ≈ 7.7 s).
DURATION = "12"


def record(out: Path, duration: str) -> Path:
    subprocess.run(
        [_cli(), "run", "errand", "--duration", duration, "--record", "mcap", "--out", out, "--quiet"], check=True
    )
    return out


@pytest.fixture(scope="module")
def studio(tmp_path_factory):
    """(page, console messages, the run folder): the errand's log open in Foxglove Studio."""
    run = record(tmp_path_factory.mktemp("errand"), DURATION)
    with opened(run, chromium()) as (page, console):
        yield page, console, run


def test_foxglove_reads_every_channel_with_its_schema_and_counts_every_message(studio):
    page, _, run = studio
    with open(run / "run.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    expected = {
        channel.topic: (summary.schemas[channel.schema_id].name, summary.statistics.channel_message_counts[cid])
        for cid, channel in summary.channels.items()
    }
    assert len(expected) >= 14
    shown = topics(page)
    assert shown == expected


def test_foxglove_finds_no_problem_with_the_file_or_the_layout(studio):
    page, console, _ = studio
    page.get_by_text("Problems", exact=True).first.click()
    page.get_by_text("No problems found").wait_for(timeout=10_000)
    # no error at all; and no warning about a channel (a refused schema is "Missing channel info
    # for channel N" for every message the layout's plots then ask for)
    assert [m for m in console if m.startswith(("error", "pageerror"))] == []
    assert [m for m in console if m.startswith("warning") and ("channel" in m or "schema" in m)] == []


def test_the_layouts_panels_show_the_run(studio):
    page, _, _ = studio
    seek(page, 9.0, float(DURATION))
    page.get_by_text("packet_activated go_to_charger").first.wait_for(timeout=10_000)
    body = page.inner_text("body")
    # every panel of the layout by its title, the plots with their series, the behaviour panel
    for title in ("world", "motor voltages (V)", "motor currents (A)", "battery", "utilities", "script and packet"):
        assert title in body, title
    for series in ("E_r", "E_l", "i_r", "i_l", "slow", "cruise"):
        assert series in body, series
    # the events panel (foxglove.Log on /log): the switch to recharge at t ≈ 7.7 s
    assert "packet_activated go_to_charger" in body


def screenshot(out: Path, at: float) -> None:
    """Opens a full errand in Foxglove, moves the playhead to ``at`` s and saves ``out``."""
    run = record(out.parent / "foxglove-errand-run", "90")
    with opened(run, chromium()) as (page, _):
        page.wait_for_timeout(15_000)  # the plots read the whole file
        seek(page, at, 90.0)
        hint = page.get_by_text("Open settings to configure topics and layers.")
        if hint.count():
            hint.first.locator("xpath=..").locator("button").click()  # the 3D panel's first-use hint
        page.locator("button[title='Data source']").first.click()  # fold the sidebar away
        page.wait_for_timeout(5_000)
        page.screenshot(path=out)


if __name__ == "__main__":
    import shutil
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        shot = Path(tmp) / "foxglove-errand.png"
        screenshot(shot, 9.0)
        shutil.copy(shot, REPO / "docs" / "images" / "foxglove-errand.png")
    print("wrote docs/images/foxglove-errand.png", file=sys.stderr)
