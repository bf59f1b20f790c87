"""Runs a command against a freshly started deckvib-server, then stops the server.

    python serve.py [--workers N] [--role supplier] SERVER_BINARY -- COMMAND...

The server gets a free port on 127.0.0.1 and a temporary SQLite database (migrated, with the
default catalogue) holding one admin key, made with `SERVER_BINARY keys create` before the
server starts (so the server requires keys) — with `--role supplier` instead a supplier key
of a new organisation, besides an admin key that keeps the server keyed; COMMAND runs with DECKVIB_URL set to the server's
base URL and DECKVIB_API_KEY to the key. The exit code
is COMMAND's (or 1 when the server does not come up); the server's log goes to stderr when
the command fails.
"""

import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main() -> int:
    args = sys.argv[1:]
    workers = "1"
    role = "admin"
    while args[:1] in (["--workers"], ["--role"]):
        if args[0] == "--workers":
            workers = args[1]
        else:
            role = args[1]
        args = args[2:]
    split = args.index("--")
    server, command = args[0], args[split + 1 :]
    with tempfile.TemporaryDirectory() as tmp:
        port = free_port()
        base = f"http://127.0.0.1:{port}"
        env = dict(
            os.environ,
            DECKVIB_DATABASE_URL=f"sqlite://{tmp}/deckvib.db",
            DECKVIB_BIND=f"127.0.0.1:{port}",
            DECKVIB_WORKERS=workers,
            DECKVIB_LOG=os.environ.get("DECKVIB_LOG", "warn"),
        )
        def admin(*argv: str) -> str | None:
            made = subprocess.run([server, *argv], env=env, capture_output=True, text=True)
            if made.returncode != 0:
                sys.stderr.write(made.stderr)
                print(f"serve.py: `{' '.join(argv)}` failed", file=sys.stderr)
                return None
            return made.stdout.strip()

        key = admin("keys", "create", "--role", "admin", "--name", "contract tests")
        if key is None:
            return 1
        if role == "supplier":
            org = admin("organisations", "create", "--name", "contract supplier")
            key = org and admin("keys", "create", "--role", "supplier", "--name",
                                "contract supplier", "--organisation", org.split()[0])
            if key is None:
                return 1
        log = open(os.path.join(tmp, "server.log"), "w+")
        proc = subprocess.Popen([server], env=env, stdout=log, stderr=subprocess.STDOUT)
        try:
            deadline = time.monotonic() + 60
            while True:
                try:
                    with urllib.request.urlopen(f"{base}/health", timeout=2) as r:
                        if r.status == 200:
                            break
                except OSError:
                    pass
                if proc.poll() is not None or time.monotonic() > deadline:
                    log.seek(0)
                    sys.stderr.write(log.read())
                    print(f"serve.py: {server} did not come up on {base}", file=sys.stderr)
                    return 1
                time.sleep(0.1)
            rc = subprocess.call(command, env=dict(os.environ, DECKVIB_URL=base, DECKVIB_API_KEY=key))
        finally:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        if rc != 0:
            log.seek(0)
            sys.stderr.write(log.read()[-20000:])
        return rc


if __name__ == "__main__":
    sys.exit(main())
