"""`rods sweep --scheduler`: a dask.distributed scheduler, checked before the first point is sent.

Each way an address can be wrong is one line (a SceneError naming the address): an empty address (an
unset shell variable), one that is not an address, one where nothing listens or nothing answers within
ANSWER_SECONDS, a server that answers but not in Dask's protocol (a web server, such as the dashboard's
port), a Dask server that is not a scheduler (a worker), and a scheduler with no worker after the
wait for workers. Dask's own `Client` waits without bound for a handshake and allocates whatever length
a foreign server's first bytes spell, so the address is probed first, each step under a deadline.
"""
import asyncio
import contextlib
import logging

from .scene.errors import SceneError

ANSWER_SECONDS = 5  # how long a --scheduler gets to accept and answer Dask's handshake
WORKER_SECONDS = 60  # how long a scheduler gets to have a worker (--worker-wait)
MAX_WORKER_SECONDS = 86400  # --worker-wait's bound: a day


def _refusal(address, problem):
    return SceneError(f"rods sweep --scheduler {address if address.strip() else repr(address)}", problem)


def _distributed():
    """dask.distributed, or the one line that says how to install it."""
    try:
        import distributed
    except ImportError:
        raise SceneError("rods sweep --scheduler", "needs dask.distributed: pip install -e '.[cluster]'") from None
    return distributed


def check_address(address):
    """The (scheme, location) of a scheduler address; an empty one or one Dask cannot parse is refused."""
    if not isinstance(address, str) or not address.strip():
        raise _refusal(str(address), "an empty address (an unset shell variable?): give tcp://HOST:PORT, or leave "
                                     "--scheduler out to run on local processes")
    _distributed()
    from distributed.comm import parse_address, parse_host_port
    from distributed.comm.registry import get_backend

    try:
        scheme, location = parse_address(address.strip())
        get_backend(scheme)
        if scheme in ("tcp", "tls"):
            host, port = parse_host_port(location)
            if not host:
                raise ValueError("no host")
            if not 0 < port < 65536:
                raise ValueError(f"port {port} is not from 1 to 65535")
    except (ValueError, TypeError) as error:  # parse_host_port: a missing or bad port too
        raise _refusal(address, f"is not a scheduler address ({_first_line(error)}); expected tcp://HOST:PORT") from None
    return scheme, location


def _first_line(error):
    text = str(error)
    return text.splitlines()[0] if text else type(error).__name__


def _root_cause(error):
    """The operating system's word for a failed connection ("Connection refused"), under Dask's wrappers."""
    while error.__cause__ is not None or error.__context__ is not None:
        error = error.__cause__ or error.__context__
    return error.strerror if isinstance(error, OSError) and error.strerror else _first_line(error)


async def _identity(address, seconds):
    """The identity the server at `address` gives, each step within `seconds`: a TCP connection, then
    Dask's handshake and its `identity` reply. Raises SceneError for every way that fails."""
    from distributed.comm import connect
    from distributed.comm.registry import get_backend
    from distributed.security import Security

    scheme, location = check_address(address)
    arguments = Security().get_connection_args("client")  # TLS as dask's configuration sets it, as Client does
    try:
        comm = await asyncio.wait_for(get_backend(scheme).get_connector().connect(location, **arguments), seconds)
    except (OSError, asyncio.TimeoutError) as error:  # refused, unreachable, or no host
        reason = "no answer" if isinstance(error, asyncio.TimeoutError) else _root_cause(error)
        raise _refusal(address, f"no scheduler answered within {seconds:g} s ({reason})") from None
    except (TypeError, ValueError) as error:  # tls:// without a TLS configuration
        raise _refusal(address, f"cannot be reached as given ({_first_line(error)})") from None
    comm.abort()  # it listens; now speak Dask to it
    try:
        comm = await asyncio.wait_for(connect(address, timeout=seconds, **arguments), seconds)
        try:
            await asyncio.wait_for(comm.write({"op": "identity", "reply": True}), seconds)
            info = await asyncio.wait_for(comm.read(), seconds)
        finally:
            comm.abort()
    except asyncio.TimeoutError:
        raise _refusal(address, f"accepted the connection but gave no Dask handshake within {seconds:g} s "
                                "(not a Dask scheduler?)") from None
    except OSError:  # CommClosedError: it hung up
        raise _refusal(address, "accepted the connection and closed it without a Dask handshake "
                                "(not a Dask scheduler?)") from None
    except MemoryError:
        raise _refusal(address, "does not speak Dask's protocol (its first bytes spell an absurd message "
                                "length): a web server, such as the dashboard's port?") from None
    except Exception as error:  # noqa: BLE001  a foreign answer fails Dask's reader in other ways
        raise _refusal(address, f"does not speak Dask's protocol ({type(error).__name__} on reading its answer): "
                                "a web server, such as the dashboard's port?") from None
    if not isinstance(info, dict) or info.get("type") != "Scheduler":
        kind = info.get("type") if isinstance(info, dict) else None
        raise _refusal(address, f"speaks Dask's protocol but is a {kind or 'server of another kind'}, not a scheduler "
                                "(give the scheduler's address)")
    return info


def client_of(address, worker_seconds=WORKER_SECONDS, answer_seconds=ANSWER_SECONDS, notice=None):
    """A distributed.Client on the scheduler at `address` that has at least one worker, or a SceneError;
    `notice` is told when the wait for a worker begins."""
    distributed = _distributed()
    check_address(address)
    address = address.strip()
    info = asyncio.run(_identity(address, answer_seconds))
    try:
        client = distributed.Client(address, timeout=answer_seconds)
    except (OSError, ValueError, TypeError, asyncio.TimeoutError) as error:  # it answered the probe a moment ago
        raise _refusal(address, f"no scheduler answered within {answer_seconds:g} s ({_first_line(error)})") from None
    if not info.get("workers") and notice:  # told once the client is connected: what follows is the wait alone
        notice(f"rods sweep --scheduler {address}: no worker yet; waiting up to {worker_seconds:g} s for one "
               "(--worker-wait SECONDS)")
    try:
        with _quiet("distributed", "tornado"):  # their logs of a lost scheduler or a Ctrl-C: the one line we print says it
            client.wait_for_workers(1, timeout=worker_seconds)
    except TimeoutError:
        client.close()
        raise _refusal(address, f"the scheduler has no worker after {worker_seconds:g} s: start one (dask worker "
                                f"{address}) or wait longer (--worker-wait SECONDS)") from None
    except OSError as error:  # CommClosedError, or no reconnection: the scheduler went away while we waited
        with _quiet("distributed", "tornado"):
            _close_quietly(client)
        raise _refusal(address, f"the scheduler went away while waiting for a worker ({_first_line(error)})") from None
    except BaseException:  # Ctrl-C while waiting: no client left behind
        with _quiet("distributed", "tornado"):
            _close_quietly(client)
        raise
    return client


def _close_quietly(client):
    """Close a client whose scheduler is gone (closing it tries to reach the scheduler once more)."""
    try:
        client.close(timeout=ANSWER_SECONDS)
    except Exception:  # noqa: BLE001  nothing is left to close cleanly
        pass


@contextlib.contextmanager
def _quiet(*names):
    """The loggers `names` and those below them (Dask sets some levels of their own) silent within the block."""
    loggers = [logging.getLogger(name) for name in names] + [
        logging.getLogger(other) for other in list(logging.root.manager.loggerDict)
        if any(other.startswith(name + ".") for name in names)]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)
