"""The online tests' shared pieces: a study served in a thread, and a plain HTTP client."""

from __future__ import annotations

import re
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path

from robosuite_sa.online.app import OnlineStudy
from robosuite_sa.online.settings import default_settings
from robosuite_sa.session.questionnaire import default_questionnaire


def make_study(directory: Path, animation_s: float = 0.05) -> OnlineStudy:
    return OnlineStudy(directory, default_settings(), default_questionnaire("study1"), animation_s)


class _NoRedirect(urllib.request.HTTPRedirectHandler):
    def redirect_request(self, *args, **kwargs):
        return None


_opener = urllib.request.build_opener(_NoRedirect)


def request(url: str, data: dict | bytes | None = None, headers: dict | None = None):
    """``(status, headers, text)`` of one request, redirects not followed."""
    body = urllib.parse.urlencode(data).encode() if isinstance(data, dict) else data
    req = urllib.request.Request(url, data=body, headers=headers or {})
    try:
        with _opener.open(req, timeout=20) as r:
            return r.status, r.headers, r.read().decode()
    except urllib.error.HTTPError as err:
        return err.code, err.headers, err.read().decode()


def page_of(text: str) -> str:
    return re.search(r"data-page='(\w+)'", text).group(1)


def enrol(base: str) -> str:
    status, headers, _ = request(base + "/start")
    assert status == 303
    return base + headers["Location"]
