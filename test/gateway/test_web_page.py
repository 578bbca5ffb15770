"""The web page in Debian's headless Chromium: it loads, shows a map built in the test, and a bag
chosen in its upload form is stored."""

from __future__ import annotations

import asyncio
import hashlib

import pytest

from davinci.store import open_store

from .chromium import Chromium, DevToolsPage
from .http_client import api


@pytest.fixture
def chromium(tmp_path):
    browser = Chromium(tmp_path / "profile")
    yield browser
    browser.close()


def test_page_shows_the_map_and_uploads_through_its_form(
    gateway, built_map, chromium, other_intel_bag, server_state
):
    admin = gateway.tokens.values["admin"]
    version = built_map["job"]["map_version"]

    async def drive() -> dict:
        page = await DevToolsPage.connect(chromium.page_websocket_url())
        try:
            await page.navigate(f"{gateway.url}/?token={admin}")
            await page.wait_for("document.body && document.body.dataset.loaded === 'true'")
            # the token left the address bar for an HttpOnly cookie
            assert await page.evaluate("location.search") == ""
            assert await page.evaluate("document.cookie") == ""
            figure = f'figure[data-map="building"][data-version="{version}"]'
            image = f"document.querySelector('{figure} img')"
            width = await page.wait_for(f"{image} && {image}.complete && {image}.naturalWidth")
            caption = await page.evaluate(
                f"document.querySelector('{figure} figcaption').textContent"
            )
            jobs = await page.evaluate("document.querySelectorAll('#jobs tr.job.succeeded').length")
            bags = await page.evaluate("document.querySelector('#bags tbody').textContent")

            await page.set_file_input("#upload-file", other_intel_bag)
            await page.evaluate("document.getElementById('upload-robot').value = 'robot1'")
            await page.evaluate("document.getElementById('upload-submit').click()")
            bag_id = await page.wait_for("document.getElementById('upload-status').dataset.bagId")
            status = await page.evaluate("document.getElementById('upload-status').textContent")
            return {
                "width": width,
                "caption": caption,
                "jobs": jobs,
                "bags": bags,
                "bag_id": bag_id,
                "status": status,
            }
        finally:
            await page.close()

    seen = asyncio.run(drive())
    maps = api(gateway, "GET", "/maps?name=building").json()["maps"]
    assert seen["width"] == maps[-1]["width"]
    assert "built anew from 1 bag" in seen["caption"]  # the version's lineage
    assert seen["jobs"] >= 1
    assert built_map["upload"]["bag"]["bag_id"] in seen["bags"]
    record = open_store("local", root=server_state / "store").get(seen["bag_id"])
    assert record is not None and record.robot == "robot1"
    assert record.sha256 == hashlib.sha256(other_intel_bag.read_bytes()).hexdigest()
    assert record.uploader == "admin"
    assert seen["bag_id"] in seen["status"]
