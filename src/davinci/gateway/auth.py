"""Who sent a request: the bearer token in ``Authorization``, or the web page's cookie.

The web page cannot put a header on a browser's navigation, so ``/?token=...`` once turns the token
into an HttpOnly, SameSite=Strict cookie. A cookie alone never authorises a write: a write sent
with the cookie must also carry ``X-Requested-With: davinci-page``, a header other sites' pages
cannot add without a CORS preflight this server never grants.
"""

from __future__ import annotations

import re

from tornado.httputil import HTTPServerRequest

from davinci.gateway.tokens import Principal, TokenRegistry, WatchedTokenFile

TOKEN_COOKIE = "davinci_token"
PAGE_HEADER = ("X-Requested-With", "davinci-page")
SAFE_METHODS = ("GET", "HEAD", "OPTIONS")


SECRET_QUERY = re.compile(r"(?i)([?&](?:token|access_token)=)[^&#]*")


def redact(uri: str) -> str:
    """``uri`` with the values of token query parameters replaced: no secret reaches a log."""
    return SECRET_QUERY.sub(r"\1[redacted]", uri)


class Unauthenticated(Exception):
    """No valid credentials (401)."""


def presented_token(request: HTTPServerRequest) -> tuple[str | None, bool]:
    """The token a request carries and whether it came from the cookie."""
    header = request.headers.get("Authorization", "")
    if header:
        scheme, _, token = header.partition(" ")
        if scheme.lower() != "bearer" or not token.strip():
            raise Unauthenticated("the Authorization header must be 'Bearer <token>'")
        return token.strip(), False
    cookie = request.cookies.get(TOKEN_COOKIE)
    return (cookie.value, True) if cookie is not None else (None, False)


def authenticate(request: HTTPServerRequest, tokens: TokenRegistry | WatchedTokenFile) -> Principal:
    token, from_cookie = presented_token(request)
    if token is None:
        raise Unauthenticated("a bearer token is required (Authorization: Bearer <token>)")
    principal = tokens.authenticate(token)
    if principal is None:
        raise Unauthenticated("the token is not valid")
    if from_cookie and request.method not in SAFE_METHODS:
        name, value = PAGE_HEADER
        if request.headers.get(name) != value:
            raise Unauthenticated(f"a write with the page cookie must send '{name}: {value}'")
    return principal
