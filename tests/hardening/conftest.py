"""Fixtures of the hardening tests: a folder of secrets watched by a file spy, a network spy."""

import pytest

from .spies import FileSpy, NetSpy, python_events


@pytest.fixture
def spies(tmp_path):
    secrets = tmp_path / "secrets"
    secrets.mkdir()
    (secrets / "secret.txt").write_text("top secret\n")
    (secrets / "other.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg"><rect id="a" width="9" height="9"/></svg>')
    (secrets / "evil.dtd").write_text('<!ENTITY evil "pwned">')
    files, net = FileSpy(secrets), NetSpy()
    with python_events() as events:
        yield {"dir": secrets, "files": files, "net": net, "events": events}
    files.close()
    net.close()
