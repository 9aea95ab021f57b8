"""``heedful access --robots marty-1 marty-2 ... --out DIR``: the router's profile, every login and each client's profile.

Every connection authenticates with a user name and a password (Zenoh's
usrpwd). Passwords are random (``secrets``, 32 URL-safe characters); none is
a placeholder, and a profile that still holds one is refused at start. Every
file written is its owner's only (0600, the folder 0700):

- ``router.json5``: the GPU host router's profile (its own password is random,
  or read from ``--router-password-file``);
- ``credentials.txt``: ``user:password`` per robot, the gateway and the laptop,
  the router's dictionary file;
- ``<user>.json5``: each client's profile (a robot's Pi, the gateway, the laptop).

TLS is the default: the router listens on ``tls/0.0.0.0:7447`` with
``DIR/ca.pem``, ``DIR/router.pem`` and ``DIR/router-key.pem`` of ``--tls``
(``/etc/heedful/tls``) and every client checks it against ``ca.pem``.
``--no-tls`` is for a closed network only.

Access control denies by default and allows:

- each robot (user name = robot id) everything under ``heedful/<its id>/**``,
  and nothing under another robot's id;
- the gateway to take every robot's triggers and requests and to publish
  responses to each robot (never a trigger, never a say request);
- the laptop to watch (subscribe), to query each service's ``info``, and to
  put only the teacher's controls (rule ``laptop-teacher-controls``):
  pause/resume a robot's quiz (``quiz/pause``) and its motors' emergency stop
  (``marty/estop``), and clear a safeguarding alert (``quiz/alert_clear``); nothing else.
"""

from __future__ import annotations

import argparse
import json
import os
import secrets
import sys
from pathlib import Path
from typing import Any, Sequence

from heedful.shared import topics
from heedful.shared.errors import ConfigError

ALL = ["put", "delete", "declare_subscriber", "declare_queryable", "query", "reply",
       "liveliness_token", "declare_liveliness_subscriber", "liveliness_query"]
PORT = 7447


def password() -> str:
    """A strong random password (192 bits)."""
    return secrets.token_urlsafe(24)


def profile(robots: Sequence[str], *, gateway: str = "gateway", laptop: str = "laptop", listen: Sequence[str] = (f"tls/0.0.0.0:{PORT}",),
            credentials: str = "/etc/heedful/credentials.txt", router_password: str, tls_dir: str = "") -> dict[str, Any]:
    """The router's Zenoh config as a dict (written out as JSON, which is valid json5)."""
    for robot in robots:
        topics.check_robot_id(robot)
    if not router_password:
        raise ConfigError("router_password", "the router needs a password of its own")
    root = topics.ROOT
    rules: list[dict[str, Any]] = []
    subjects: list[dict[str, Any]] = []
    policies: list[dict[str, Any]] = []
    for robot in [*robots, gateway]:
        rules.append({"id": f"{robot}-own", "permission": "allow", "flows": ["ingress", "egress"], "messages": ALL,
                      "key_exprs": [f"{root}/{robot}/**"]})
        subjects.append({"id": robot, "usernames": [robot]})
        policies.append({"rules": [f"{robot}-own"], "subjects": [robot]})
    trigger, request, response = topics.TRIGGER.every_robot(), topics.RESPONSE_REQUEST.every_robot(), topics.RESPONSE.every_robot()
    info, estop = f"{root}/*/*/{topics.INFO_NAME}", topics.ESTOP.every_robot()
    rules += [
        # The gateway takes triggers and requests in, and sends only responses out.
        {"id": "gateway-triggers", "permission": "allow", "flows": ["ingress"], "messages": ["declare_subscriber"], "key_exprs": [trigger]},
        {"id": "gateway-triggers-in", "permission": "allow", "flows": ["egress"], "messages": ["put"], "key_exprs": [trigger]},
        {"id": "gateway-requests", "permission": "allow", "flows": ["ingress"], "messages": ["declare_queryable", "reply"], "key_exprs": [request]},
        {"id": "gateway-requests-in", "permission": "allow", "flows": ["egress"], "messages": ["query"], "key_exprs": [request]},
        {"id": "gateway-responses", "permission": "allow", "flows": ["ingress"], "messages": ["put"], "key_exprs": [response]},
        # The laptop watches everything, asks services how they are, and may pause a quiz or stop a robot.
        {"id": "laptop-watch", "permission": "allow", "flows": ["ingress"],
         "messages": ["declare_subscriber", "declare_liveliness_subscriber", "liveliness_query"], "key_exprs": [f"{root}/**"]},
        {"id": "laptop-watch-in", "permission": "allow", "flows": ["egress"], "messages": ["put", "delete", "liveliness_token"],
         "key_exprs": [f"{root}/**"]},
        {"id": "laptop-info", "permission": "allow", "flows": ["ingress"], "messages": ["query"], "key_exprs": [info]},
        {"id": "laptop-info-in", "permission": "allow", "flows": ["egress"], "messages": ["reply"], "key_exprs": [info]},
        # The classroom page's controls (and clearing a safeguarding alert), and nothing else the laptop could put.
        {"id": "laptop-teacher-controls", "permission": "allow", "flows": ["ingress"], "messages": ["put"],
         "key_exprs": [topics.QUIZ_PAUSE.every_robot(), estop, topics.ALERT_CLEAR.every_robot()]},
    ]
    subjects.append({"id": laptop, "usernames": [laptop]})
    gateway_rules = ["gateway-triggers", "gateway-triggers-in", "gateway-requests", "gateway-requests-in", "gateway-responses"]
    laptop_rules = ["laptop-watch", "laptop-watch-in", "laptop-info", "laptop-info-in", "laptop-teacher-controls"]
    policies += [{"rules": gateway_rules, "subjects": [gateway]}, {"rules": laptop_rules, "subjects": [laptop]}]
    config: dict[str, Any] = {
        "mode": "router",
        "listen": {"endpoints": list(listen)},
        "connect": {"endpoints": []},
        "scouting": {"multicast": {"enabled": False}},
        "transport": {"auth": {"usrpwd": {"user": "router", "password": router_password, "dictionary_file": credentials}}},
        "access_control": {"enabled": True, "default_permission": "deny", "rules": rules, "subjects": subjects, "policies": policies},
    }
    if tls_dir:
        config["transport"]["link"] = {"tls": {"root_ca_certificate": f"{tls_dir}/ca.pem", "listen_certificate": f"{tls_dir}/router.pem",
                                               "listen_private_key": f"{tls_dir}/router-key.pem"}}
    return config


def client_profile(user: str, secret: str, *, connect: str, tls_dir: str = "") -> dict[str, Any]:
    """A client's Zenoh config (a robot's Pi, the gateway, a laptop): through the router, logged in."""
    config: dict[str, Any] = {
        "mode": "client",
        "connect": {"endpoints": [connect]},
        "scouting": {"multicast": {"enabled": False}},
        "transport": {"auth": {"usrpwd": {"user": user, "password": secret}}},
    }
    if tls_dir:
        config["transport"]["link"] = {"tls": {"root_ca_certificate": f"{tls_dir}/ca.pem"}}
    return config


def write_private(path: Path, text: str) -> None:
    """Write ``path`` readable and writable by its owner only (0600), whatever the umask."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    os.fchmod(fd, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(text)


def write_all(out: Path, robots: Sequence[str], *, gateway: str, laptop: str, host: str, tls_dir: str,
              credentials: str, router_password: str = "") -> dict[str, str]:
    """Write the router's profile, the credentials and every client's profile into ``out``; returns the logins."""
    scheme = "tls" if tls_dir else "tcp"
    logins = {user: password() for user in [*robots, gateway, laptop]}
    router = profile(robots, gateway=gateway, laptop=laptop, listen=[f"{scheme}/0.0.0.0:{PORT}"], credentials=credentials,
                     router_password=router_password or password(), tls_dir=tls_dir)
    out.mkdir(mode=0o700, parents=True, exist_ok=True)
    os.chmod(out, 0o700)
    write_private(out / "router.json5", json.dumps(router, indent=2) + "\n")
    write_private(out / "credentials.txt", "".join(f"{user}:{secret}\n" for user, secret in logins.items()))
    for user, secret in logins.items():
        client = client_profile(user, secret, connect=f"{scheme}/{host}:{PORT}", tls_dir=tls_dir)
        write_private(out / f"{user}.json5", json.dumps(client, indent=2) + "\n")
    return logins


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful access``."""
    parser = argparse.ArgumentParser(prog="heedful access", description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", required=True, metavar="ID")
    parser.add_argument("--out", required=True, type=Path, metavar="DIR", help="where the profiles and credentials go (made 0700)")
    parser.add_argument("--gateway", default="gateway", help="the gateway's user name (and robot id)")
    parser.add_argument("--laptop", default="laptop", help="the watching laptop's user name")
    parser.add_argument("--host", default="heedful-host.local", help="the router's host name, as clients reach it")
    parser.add_argument("--credentials", default="/etc/heedful/credentials.txt", help="where credentials.txt is installed on the host")
    parser.add_argument("--router-password-file", type=Path, help="the router's own password (first line); default: random")
    tls = parser.add_mutually_exclusive_group()
    tls.add_argument("--tls", default="/etc/heedful/tls", metavar="DIR", help="certificates on the machines (default %(default)s)")
    tls.add_argument("--no-tls", action="store_true", help="plain TCP: only on a network nobody else can reach")
    args = parser.parse_args(argv)
    try:
        router_password = ""
        if args.router_password_file:
            router_password = args.router_password_file.read_text().splitlines()[0].strip() if args.router_password_file.exists() else ""
            if len(router_password) < 16:
                raise ConfigError("router_password", f"{args.router_password_file} must hold a password of 16 characters or more")
        write_all(args.out, args.robots, gateway=args.gateway, laptop=args.laptop, host=args.host,
                  tls_dir="" if args.no_tls else args.tls, credentials=args.credentials, router_password=router_password)
    except (ConfigError, OSError) as exc:  # a bad robot id or password file, named
        print(f"heedful access: {exc}", file=sys.stderr)
        return 2
    print(f"wrote router.json5, credentials.txt and {len(args.robots) + 2} client profiles to {args.out} (each 0600)")
    return 0
