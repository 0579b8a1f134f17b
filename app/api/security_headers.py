"""ASGI middleware adding the security headers of every response (pages, API, docs).

The CSP allows scripts from this service only (no inline script: page data travels in
``<script type="application/json">`` blocks, which are not executed), inline styles (Plotly
and Swagger UI set them), images from here, ``data:`` and ``blob:`` URLs (Plotly renders a
PNG download from a blob of the figure's SVG), and no framing by any site.
"""

from __future__ import annotations

CSP = ("default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
       "img-src 'self' data: blob:; font-src 'self'; connect-src 'self'; object-src 'none'; "
       "base-uri 'none'; form-action 'self'; frame-ancestors 'none'")
HEADERS = [
    (b"content-security-policy", CSP.encode()),
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"same-origin"),
    (b"x-frame-options", b"DENY"),
    (b"cross-origin-opener-policy", b"same-origin"),
]


class SecurityHeaders:
    """ASGI middleware adding the security headers (CSP, frame, referrer and content-type policies)
    to every HTTP answer.
    """
    def __init__(self, app) -> None:
        self.app = app

    async def __call__(self, scope, receive, send):
        """ASGI entry: HTTP answers get the headers; other scopes pass through."""
        if scope["type"] != "http":
            return await self.app(scope, receive, send)

        async def send_with_headers(message):
            if message["type"] == "http.response.start":
                message["headers"] = [*message.get("headers", ()), *HEADERS]
            await send(message)

        await self.app(scope, receive, send_with_headers)
