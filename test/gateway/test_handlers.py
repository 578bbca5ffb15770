"""The Tornado application in this process (tornado.testing), with a real store in a tmp dir and
the real server node on the session's roscore behind the ROS bridge."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from tornado.testing import AsyncHTTPTestCase, gen_test

from davinci.gateway.app import make_app
from davinci.gateway.config import GatewayConfig
from davinci.gateway.context import GatewayContext
from davinci.gateway.openapi import API_PREFIX
from davinci.gateway.ros_bridge import RosBridge
from davinci.gateway.tokens import load_tokens
from davinci.store import open_store


@pytest.fixture(scope="class")
def gateway_parts(request, davinci_server, tokens, tmp_path_factory, intel_bag):
    request.cls.tokens = tokens
    request.cls.state_root = tmp_path_factory.mktemp("handler-state")
    request.cls.bag = intel_bag
    request.cls.bridge = RosBridge(timeout_s=30)


@pytest.mark.usefixtures("gateway_parts")
class GatewayHandlerTest(AsyncHTTPTestCase):
    state_root: Path
    bag: Path

    def get_app(self):
        self.state_dir = self.state_root / self._testMethodName  # a fresh store for each test
        config = GatewayConfig(
            state_dir=self.state_dir, rate=0.01, burst=5, max_upload_bytes=2**20,
            max_request_bytes=2**16,
        )  # fmt: skip
        self.store = open_store("local", root=self.state_dir / "store")
        self.context = GatewayContext(
            config=config,
            tokens=load_tokens(self.tokens.path),
            store=self.store,
            bridge=self.bridge,
        )
        return make_app(self.context)

    def get_httpserver_options(self):
        return {"max_body_size": 2**16}  # as start_server sets it from max_request_bytes

    def auth(self, who: str = "admin") -> dict[str, str]:
        return self.tokens.header(who)

    def test_rate_limit_answers_429_with_retry_after(self):
        statuses = [
            self.fetch(f"{API_PREFIX}/robots", headers=self.auth("reader")).code for _ in range(5)
        ]
        assert statuses == [200] * 5
        refused = self.fetch(f"{API_PREFIX}/robots", headers=self.auth("reader"))
        assert refused.code == 429
        assert int(refused.headers["Retry-After"]) >= 1
        assert "rate limit" in json.loads(refused.body)["error"]
        # another holder has a bucket of its own
        assert self.fetch(f"{API_PREFIX}/robots", headers=self.auth("admin")).code == 200

    def test_openapi_document_lists_every_route(self):
        answer = self.fetch(f"{API_PREFIX}/openapi.json", headers=self.auth())
        document = json.loads(answer.body)
        assert document["openapi"].startswith("3.")
        for path in ("/bags", "/maps/{name}", "/maps/{name}.png", "/jobs/{job_id}"):
            assert f"{API_PREFIX}{path}" in document["paths"]
        assert f"{API_PREFIX}/services/davinci/build_map" in document["paths"]
        assert document["paths"]["/healthz"]["get"]["security"] == []

    def test_page_cookie_authorises_reads_and_page_writes_only(self):
        token = self.tokens.values["admin"]
        login = self.fetch(f"/?token={token}", follow_redirects=False)
        assert login.code == 302 and login.headers["Location"] == "/"
        cookie = login.headers["Set-Cookie"]
        assert "HttpOnly" in cookie and "SameSite=Strict" in cookie
        jar = {"Cookie": cookie.split(";")[0]}
        page = self.fetch("/", headers=jar)
        assert page.code == 200 and b"upload-form" in page.body
        assert self.fetch("/assets/app.js", headers=jar).code == 200
        assert self.fetch(f"{API_PREFIX}/bags", headers=jar).code == 200
        upload = f"{API_PREFIX}/bags?robot=robot1"
        body = self.bag.read_bytes()
        forged = self.fetch(upload, method="POST", body=body, headers=jar)
        assert forged.code == 401 and "X-Requested-With" in json.loads(forged.body)["error"]
        assert self.store.list() == []
        from_page = {**jar, "X-Requested-With": "davinci-page"}
        assert self.fetch(upload, method="POST", body=body, headers=from_page).code == 201
        assert self.fetch("/?token=dvt_wrong", follow_redirects=False).code == 401

    @gen_test(timeout=60)
    async def test_chunked_upload_over_the_limit_is_413_and_nothing_is_stored(self):
        chunk = b"\0" * 65536

        async def produce(write):
            for _ in range(24):  # 1.5 MB against a 1 MB limit, with no Content-Length
                await write(chunk)

        answer = await self.http_client.fetch(
            self.get_url(f"{API_PREFIX}/bags?robot=robot1"),
            method="POST",
            headers=self.auth(),
            body_producer=produce,
            raise_error=False,
        )
        assert answer.code == 413
        assert self.store.list() == []
        assert [p for p in (self.state_dir / "gateway-uploads").rglob("*") if p.is_file()] == []

    def test_an_oversize_message_body_is_413_not_a_dropped_connection(self):
        body = json.dumps({"map_name": "x" * 70000}).encode()
        for path in ("services/davinci/list_maps", "maps/office/build"):
            answer = self.fetch(
                f"{API_PREFIX}/{path}", method="POST", body=body, headers=self.auth()
            )
            assert answer.code == 413, path
            assert "the limit is 65536" in json.loads(answer.body)["error"]
        small = self.fetch(
            f"{API_PREFIX}/services/davinci/list_maps", method="POST", body=b"{}",
            headers=self.auth(),
        )  # fmt: skip
        assert small.code == 200

    def test_bag_streams_to_disk_and_is_committed(self):
        answer = self.fetch(
            f"{API_PREFIX}/bags?robot=robot1",
            method="POST",
            body=self.bag.read_bytes(),
            headers=self.auth(),
        )
        assert answer.code in (200, 201)
        record = self.store.get(json.loads(answer.body)["bag"]["bag_id"])
        assert record is not None and record.uploader == "admin"
        assert [p for p in (self.state_dir / "gateway-uploads").rglob("*") if p.is_file()] == []
