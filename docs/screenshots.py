"""The README's screenshot of the agent player, taken in a real browser:
``python docs/screenshots.py`` writes docs/img/agent_player.png.

Voila serves notebooks/demo.ipynb; headless Chromium (/usr/bin/chromium, driven by
Playwright) presses *episode* a few times and *step* twice, then photographs the
player: buttons, picture and the printed update, as a student sees them.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.demo import CHROMIUM, voila_server  # noqa: E402

OUT = ROOT / "docs" / "img" / "agent_player.png"
PLAYER = ".mqteach-agent-player"


def press(page, button: str) -> None:
    """Press a player button and wait until the printed update has changed."""
    text = page.locator(f"{PLAYER} .mqteach-transition").inner_text()
    page.locator(f"{PLAYER} {button}").click()
    page.wait_for_function(
        "(old) => document.querySelector('.mqteach-transition').textContent !== old",
        arg=text,
        timeout=60_000,
    )


def main(episodes: int = 24) -> Path:
    from playwright.sync_api import sync_playwright

    with voila_server(ROOT / "notebooks" / "demo.ipynb") as url, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        try:
            page = browser.new_page(viewport={"width": 1100, "height": 900})
            page.goto(url, timeout=120_000)
            page.locator(f"{PLAYER} .mqteach-step").wait_for(timeout=120_000)
            for _ in range(episodes):
                press(page, ".mqteach-episode")
            for _ in range(2):
                press(page, ".mqteach-step")
            page.wait_for_timeout(500)  # the last picture arrives after the text
            page.locator(PLAYER).screenshot(path=str(OUT))
        finally:
            browser.close()
    return OUT


if __name__ == "__main__":
    print("wrote", main())
