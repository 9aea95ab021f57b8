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

Access control denies by default. Its rules are derived from the topic table
(``shared/topics.py``: each key's publishers and consumers, and
``topics.RUNS_ON``, which says where each service runs), never listed by hand:

- a robot (user name = robot id) may put the keys its own services publish,
  under its own id only, and hear the keys its services consume, under its
  own id only; never another robot's keys, nor the keys the gateway or the
  laptop publish (``gateway/response``, ``gateway/reply``, ...);
- the gateway may hear, for every robot, what it consumes (triggers, pending
  triggers, the child's questions), answer ``gateway/request`` queries, and
  put only what it publishes (responses, prepared replies, replies to a
  child's question): never a trigger, never a say request;
- the laptop may watch (subscribe to what the laptop's services consume, ask
  each service's ``info``) and put only the teacher's controls (rule
  ``laptop-teacher-controls``): pause/resume a robot's quiz (``quiz/pause``)
  its motors' emergency stop (``marty/estop``) and clear a safeguarding
  alert (``quiz/alert_clear``); nothing else.

Each machine also has its services' own keys: ``<service>/error``, the
``info`` queryable and the liveliness token, under its own id.

A classroom may have several gateways (``--gateway gpu-a gpu-b``), each with
its own login. Each may declare only its own ``heedful/<gateway>/gateway/serving``
token (``services/gateway/ownership.py``), which says it takes robots' work;
robots may watch every gateway's serving token, and no one else may declare one.
"""

from __future__ import annotations

import argparse
import json
import os
import secrets
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from heedful.shared import topics
from heedful.shared.errors import ConfigError

PORT = 7447


def password() -> str:
    """A strong random password (192 bits)."""
    return secrets.token_urlsafe(24)


def _rule(rule_id: str, flow: str, messages: Sequence[str], keys: Sequence[str]) -> dict[str, Any]:
    return {"id": rule_id, "permission": "allow", "flows": [flow], "messages": list(messages), "key_exprs": sorted(set(keys))}


def machine_rules(machine: str, prefix: str, rule_id: str) -> list[dict[str, Any]]:
    """The rules of one machine (``robot``, ``gateway`` or ``laptop``), derived from the topic table.

    ``prefix`` is the robot-id chunk of the keys it may use: its own id for a
    robot, ``*`` for the gateway (which serves every robot) and the laptop
    (which watches every robot). Ingress is what the machine sends into the
    router, egress what the router passes on to it.
    """
    root = topics.ROOT
    # A wildcard subscription in reach: ``heedful/<id>/**`` for a robot, ``heedful/**`` for a watcher.
    reach = f"{root}/**" if prefix == "*" else f"{root}/{prefix}/**"
    put: list[str] = []
    hear: list[str] = []
    ask: list[str] = []
    answer: list[str] = []
    for topic in topics.TOPICS:
        key = f"{root}/{prefix}/{topic.service}/{topic.name}"
        sends = machine in topics.machines(topic.publishers)
        gets = machine in topics.machines(topic.consumers)
        if topic.queried:
            if sends:
                ask.append(key)
            if gets:
                answer.append(key)
        else:
            if sends:
                put.append(key)
            if gets:
                hear.append(key)
    errors_heard = any(machine in topics.RUNS_ON[s] for s in topics.error_topic("any").consumers)
    rules: list[dict[str, Any]] = []
    if put:
        rules.append(_rule(f"{rule_id}-put", "ingress", ["put"], put))
        # Told of the subscribers to what it puts (a publisher's matching status: the quiz waits for its first
        # listener). A declaration carries the subscriber's key expression, which may be a wildcard of every
        # robot's (the gateway's, a laptop's): being told one exists gives no data, so any is passed on.
        rules.append(_rule(f"{rule_id}-put-listeners", "egress", ["declare_subscriber"], [f"{root}/**"]))
    if hear or errors_heard:
        errors = [f"{root}/{prefix}/*/{topics.ERROR_NAME}"] if errors_heard else []
        # Declaring a subscriber (a wildcard one too: the logger's, a monitor's) gives
        # nothing by itself; what reaches it is only the keys allowed out below.
        rules.append(_rule(f"{rule_id}-subscribe", "ingress", ["declare_subscriber"], [reach]))
        rules.append(_rule(f"{rule_id}-hear", "egress", ["put"], [*hear, *errors]))
    if ask:
        rules.append(_rule(f"{rule_id}-ask", "ingress", ["query"], ask))
        rules.append(_rule(f"{rule_id}-ask-answers", "egress", ["reply"], ask))
    if answer:
        rules.append(_rule(f"{rule_id}-answer", "ingress", ["declare_queryable", "reply"], answer))
        rules.append(_rule(f"{rule_id}-answer-queries", "egress", ["query"], answer))
    # Every service's info queryable answers whoever may watch; a machine asks those in its reach.
    info = f"{root}/{prefix}/*/{topics.INFO_NAME}"
    rules.append(_rule(f"{rule_id}-info", "ingress", ["query"], [info]))
    rules.append(_rule(f"{rule_id}-info-answers", "egress", ["reply"], [info]))
    rules.append(_rule(f"{rule_id}-info-answerers", "egress", ["declare_queryable"], [f"{root}/**"]))
    # Liveliness: which services are up, in its reach.
    rules.append(_rule(f"{rule_id}-alive", "ingress", ["declare_liveliness_subscriber", "liveliness_query"], [reach]))
    rules.append(_rule(f"{rule_id}-alive-seen", "egress", ["liveliness_token"], [reach]))
    return rules


def own_rules(user: str, services: Sequence[str], rule_id: str) -> list[dict[str, Any]]:
    """A machine's services' own keys under its own id: errors, the info queryable, the liveliness token."""
    errors = [topics.error_topic(s).key(user) for s in services]
    infos = [topics.info_key(user, s) for s in services]
    alive = [topics.alive_key(user, s) for s in services]
    return [
        _rule(f"{rule_id}-errors", "ingress", ["put"], errors),
        _rule(f"{rule_id}-info-queryable", "ingress", ["declare_queryable", "reply"], infos),
        # A query for one service's info, or for all of this machine's services (heedful/<id>/*/info).
        _rule(f"{rule_id}-info-queries", "egress", ["query"], [*infos, topics.info_key(user, "*")]),
        _rule(f"{rule_id}-tokens", "ingress", ["liveliness_token"], alive),
    ] if services else []


def profile(robots: Sequence[str], *, gateway: str | Sequence[str] = "gateway", laptop: str = "laptop",
            listen: Sequence[str] = (f"tls/0.0.0.0:{PORT}",), credentials: str = "/etc/heedful/credentials.txt", router_password: str,
            tls_dir: str = "") -> dict[str, Any]:
    """The router's Zenoh config as a dict (written out as JSON, which is valid json5).

    The rules come from the topic table (:func:`machine_rules`): one set per
    robot under its own id, one per gateway and one for the laptop.
    """
    gateways = [gateway] if isinstance(gateway, str) else list(gateway)
    for user in (*robots, *gateways, laptop):
        topics.check_robot_id(user)
    if not gateways or len({*robots, *gateways, laptop}) != len(robots) + len(gateways) + 1:
        raise ConfigError("robots", "every robot, each gateway and the laptop need user names of their own")
    if not router_password:
        raise ConfigError("router_password", "the router needs a password of its own")
    rules: list[dict[str, Any]] = []
    subjects: list[dict[str, Any]] = []
    policies: list[dict[str, Any]] = []
    for user, machine in [*((robot, "robot") for robot in robots), *((g, "gateway") for g in gateways), (laptop, "laptop")]:
        prefix = user if machine == "robot" else "*"
        services = [
            s for s, where in topics.RUNS_ON.items() if machine in where and s not in ("tools", "logger" if machine == "laptop" else "")
        ]
        mine = machine_rules(machine, prefix, user) + own_rules(user, services if machine != "laptop" else [], f"{user}-own")
        if machine == "gateway":  # its own serving token only: it alone says it takes robots' work
            mine.append(_rule(f"{user}-own-serving", "ingress", ["liveliness_token"], [topics.serving_key(user)]))
        if machine == "robot":  # which gateways serve (a robot's reach is its own id's keys otherwise)
            mine += [_rule(f"{user}-gateways-serving", "ingress", ["declare_liveliness_subscriber", "liveliness_query"],
                           [topics.serving_key("*")]),
                     _rule(f"{user}-gateways-serving-seen", "egress", ["liveliness_token"], [topics.serving_key("*")])]
        if machine == "laptop":
            for rule in mine:  # the name the README and the dashboard's docs give the laptop's only puts
                if rule["id"] == f"{user}-put":
                    rule["id"] = f"{user}-teacher-controls"
        rules += mine
        subjects.append({"id": user, "usernames": [user]})
        policies.append({"rules": [rule["id"] for rule in mine], "subjects": [user]})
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


def write_all(out: Path, robots: Sequence[str], *, gateway: str | Sequence[str], laptop: str, host: str, tls_dir: str,
              credentials: str, router_password: str = "") -> dict[str, str]:
    """Write the router's profile, the credentials and every client's profile into ``out``; returns the logins."""
    scheme = "tls" if tls_dir else "tcp"
    logins = {user: password() for user in [*robots, *([gateway] if isinstance(gateway, str) else gateway), laptop]}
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
    parser.add_argument("--gateway", nargs="+", default=["gateway"], metavar="ID",
                        help="the gateways' user names (each its --robot-id): one login each")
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
    print(f"wrote router.json5, credentials.txt and {len(args.robots) + len(args.gateway) + 1} client profiles to {args.out} (each 0600)")
    return 0
