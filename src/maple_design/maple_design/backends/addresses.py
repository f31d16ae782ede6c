"""Who may be contacted: scheduler addresses checked before any connection is made.

Dask workers execute whatever the scheduler sends them, and a scheduler runs whatever its
clients submit, so plain `tcp://` is accepted only on this machine's loopback; anything else
needs Dask's TLS security with certificates. Host names other than `localhost` are never
resolved here (no lookup leaves this machine) and count as remote.
"""

from __future__ import annotations

import ipaddress
from urllib.parse import urlsplit

from maple_design.backends.backend import BackendError
from maple_design.backends.cluster_config import TlsFiles

LOOPBACK_HOST = '127.0.0.1'
"""Where a scheduler the project starts listens unless the user names an interface."""
SCHEMES = ('tcp', 'tls')


class InsecureConnectionError(BackendError):
    """A connection over the network without TLS, refused before anything is contacted."""


def is_loopback(host: str) -> bool:
    """Return True for `localhost` and literal loopback addresses (127.0.0.0/8, ::1)."""
    if host == 'localhost':
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def split_address(address: str) -> tuple[str, str]:
    """Return the scheme ('tcp' or 'tls') and host of a scheduler address.

    Raises:
        BackendError: unless `address` is tcp://HOST:PORT or tls://HOST:PORT.
    """
    try:
        parts = urlsplit(address)
        port = parts.port
    except ValueError:
        parts, port = None, None
    if parts is None or parts.scheme not in SCHEMES or not parts.hostname or port is None:
        raise BackendError(f'--scheduler {address[:80]!r}: expected tcp://HOST:PORT, '
                           'tls://HOST:PORT or local')
    return parts.scheme, parts.hostname


def check_scheduler_address(address: str, tls: TlsFiles | None) -> None:
    """Raise unless connecting to `address` is safe with these certificates.

    Raises:
        InsecureConnectionError: for plain tcp:// to a host that is not loopback.
        BackendError: for tls:// without certificates, or certificates with tcp://.
    """
    scheme, host = split_address(address)
    if scheme == 'tcp' and not is_loopback(host):
        raise InsecureConnectionError(
            f'refusing plain tcp:// to {host}, which is not this machine: Dask workers execute '
            f'what the scheduler sends, so a scheduler over a network needs TLS (tls://{host}:'
            'PORT, with tls: {ca_file, cert, key} in --cluster-config)')
    if scheme == 'tls' and tls is None:
        raise BackendError(f'{address} needs the TLS certificates: give tls: '
                           '{ca_file, cert, key} in --cluster-config')
    if scheme == 'tcp' and tls is not None:
        raise BackendError(f'{address} is plain tcp:// but the cluster config has tls: '
                           f'connect with tls://{address.split("://", 1)[1]}')


def check_listening_interface(interface: str | None, tls: TlsFiles | None) -> None:
    """Raise if a scheduler would listen on a network interface without TLS.

    Raises:
        InsecureConnectionError: for an interface given without certificates.
    """
    if interface is not None and tls is None:
        raise InsecureConnectionError(
            f'refusing to start a scheduler on interface {interface} without TLS: it would '
            'be reachable over the network and Dask workers execute what the scheduler '
            'sends; give tls: {ca_file, cert, key} in the cluster config')
