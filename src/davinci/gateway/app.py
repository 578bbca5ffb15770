"""The gateway's Tornado application: routes, and the HTTP(S) server that serves them."""

from __future__ import annotations

import ssl

import tornado.httpserver
import tornado.web
from tornado.log import access_log

from davinci.gateway.auth import redact
from davinci.gateway.context import GatewayContext
from davinci.gateway.handlers import (
    BagHandler,
    BagsHandler,
    HealthHandler,
    JobHandler,
    JobsHandler,
    MapBuildHandler,
    MapHandler,
    MapLocalizeHandler,
    MapPlanHandler,
    MapsHandler,
    NotFoundHandler,
    OpenApiHandler,
    RobotsHandler,
    ServiceHandler,
    TopicHandler,
)
from davinci.gateway.openapi import API_PREFIX, openapi_document
from davinci.gateway.page import AssetHandler, PageHandler

# A ROS graph name below the root: segments of letters, digits and '_', no '..' or '//'.
GRAPH_NAME = r"((?:[A-Za-z][A-Za-z0-9_]*/)*[A-Za-z][A-Za-z0-9_]*)"


def log_request(handler: tornado.web.RequestHandler) -> None:
    """Tornado's access log line, with the token of ``/?token=...`` redacted."""
    status = handler.get_status()
    log = access_log.info if status < 400 else access_log.warning
    if status >= 500:
        log = access_log.error
    request = handler.request
    elapsed_ms = 1000.0 * request.request_time()
    uri = redact(request.uri)
    log("%d %s %s (%s) %.2fms", status, request.method, uri, request.remote_ip, elapsed_ms)


def make_app(context: GatewayContext) -> tornado.web.Application:
    config = context.config
    document = openapi_document(config.services, config.topics)
    api = API_PREFIX
    shared = {"context": context}
    return tornado.web.Application(
        [
            (r"/healthz", HealthHandler),
            (r"/", PageHandler, shared),
            (r"/assets/([a-z][a-z_-]*\.(?:js|css))", AssetHandler, shared),
            (rf"{api}/openapi\.json", OpenApiHandler, {**shared, "document": document}),
            (rf"{api}/robots", RobotsHandler, shared),
            (rf"{api}/bags", BagsHandler, shared),
            (rf"{api}/bags/([^/]+)", BagHandler, shared),
            (rf"{api}/maps", MapsHandler, shared),
            (rf"{api}/maps/([^/]+?)/build", MapBuildHandler, shared),
            (rf"{api}/maps/([^/]+?)/localize", MapLocalizeHandler, shared),
            (rf"{api}/maps/([^/]+?)/plan", MapPlanHandler, shared),
            (rf"{api}/maps/([^/]+?)(?:\.(png|zip))?", MapHandler, shared),
            (rf"{api}/jobs", JobsHandler, shared),
            (rf"{api}/jobs/([^/]+)", JobHandler, shared),
            (rf"{api}/services/{GRAPH_NAME}", ServiceHandler, shared),
            (rf"{api}/topics/{GRAPH_NAME}", TopicHandler, shared),
        ],
        default_handler_class=NotFoundHandler,
        default_handler_args=shared,
        compress_response=False,
        log_function=log_request,
    )


def start_server(context: GatewayContext) -> tornado.httpserver.HTTPServer:
    """Listen on the configured address (TLS when a certificate is configured)."""
    config = context.config
    ssl_context = None
    if config.tls:
        ssl_context = ssl.create_default_context(ssl.Purpose.CLIENT_AUTH)
        ssl_context.load_cert_chain(str(config.tls_cert), str(config.tls_key))
    server = tornado.httpserver.HTTPServer(
        make_app(context),
        ssl_options=ssl_context,
        max_body_size=config.max_request_bytes,
        idle_connection_timeout=60,
    )
    server.listen(config.port, address=config.bind)
    return server
