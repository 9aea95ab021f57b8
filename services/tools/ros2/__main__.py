"""``heedful ros2``: observation, trigger, response and robot status as ROS 2 topics over rmw_zenoh.

On the Pi, beside a ROS 2 Jazzy installation that uses rmw_zenoh:

    heedful ros2 --zenoh-config /etc/heedful/zenoh.json5

subscribes to this robot's heedful keys (through heedful's own Zenoh
session) and publishes each message CDR-encoded as ``heedful_msgs`` on the
keys rmw_zenoh uses, through a second session connected like a ROS 2 node's
(a peer of the rmw_zenohd router on ``tcp/127.0.0.1:7447``; ``--ros-connect``
says where else). A ROS 2 node then subscribes to
``/<namespace>/heedful/observation`` and the others as to any topic. The node
and its publishers are announced in ROS 2's graph, so ``ros2 topic list`` sees them.
"""

from __future__ import annotations

import argparse
import logging
import os
import time
from collections.abc import Sequence
from pathlib import Path

import msgspec
import zenoh

from heedful.shared import config as cfg
from heedful.shared import systemd, topics
from heedful.shared.bus import Decoded, Inbox, decode_sample
from heedful.shared.errors import ConfigError
from heedful.shared.service import SECTIONS, common_arguments, open_session, robot_id_from, setup_logging, stop_on_signals

from . import rmw_zenoh
from .bridge import Ros2Bridge

log = logging.getLogger(__name__)

#: Where a ROS 2 node with rmw_zenoh's default session config finds its router.
RMW_ZENOH_ROUTER = "tcp/127.0.0.1:7447"


def ros_session_config(args: argparse.Namespace) -> zenoh.Config:
    """The ROS side's Zenoh config: ``--ros-zenoh-config``, else rmw_zenoh's defaults for a session."""
    try:
        if args.ros_zenoh_config:
            conf = zenoh.Config.from_file(str(args.ros_zenoh_config))
        else:
            conf = zenoh.Config()
            conf.insert_json5("mode", '"peer"')
            conf.insert_json5("listen/endpoints", '["tcp/127.0.0.1:0"]')
            conf.insert_json5("scouting/multicast/enabled", "false")
            conf.insert_json5("connect/endpoints", msgspec.json.encode([RMW_ZENOH_ROUTER]).decode())
        if args.ros_connect:
            conf.insert_json5("connect/endpoints", msgspec.json.encode(args.ros_connect).decode())
    except (zenoh.ZError, OSError) as exc:
        raise ConfigError("--ros-zenoh-config", f"{args.ros_zenoh_config or 'built-in defaults'}: {exc}") from exc
    return conf


def domain_id(value: str) -> int:
    """``ROS_DOMAIN_ID``'s range: 0 to 232."""
    if not value.isdigit() or not 0 <= int(value) <= 232:
        raise ConfigError("--domain-id", f"{value!r} is not a ROS domain id (0 to 232)")
    return int(value)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful ros2``."""
    parser = argparse.ArgumentParser(prog="heedful ros2", description=__doc__.splitlines()[0])
    parser.add_argument("--namespace", help="ROS 2 namespace (default: the robot id, '-' as '_': /marty_1)")
    parser.add_argument("--node-name", default="heedful_bridge", help="ROS 2 node name (default heedful_bridge)")
    parser.add_argument("--domain-id", default=os.environ.get("ROS_DOMAIN_ID", "0"), help="ROS_DOMAIN_ID (default $ROS_DOMAIN_ID, else 0)")
    parser.add_argument("--ros-connect", action="append", default=[], metavar="ENDPOINT",
                        help=f"the ROS side's router (default {RMW_ZENOH_ROUTER}, rmw_zenohd's; repeatable)")
    parser.add_argument("--ros-zenoh-config", type=Path, help="the ROS side's Zenoh config (e.g. rmw_zenoh's session config)")
    common_arguments(parser)
    args = parser.parse_args(argv)
    setup_logging(args.log_level)
    stop = stop_on_signals()
    # A HeedfulError (a bad name, a bad Zenoh config) is one line and its exit code (services/cli.py).
    robot_id = topics.check_robot_id(robot_id_from(args, cfg.read_host_file(args.config, SECTIONS)))
    bridge = Ros2Bridge(args.namespace or rmw_zenoh.namespace_for(robot_id), domain_id=domain_id(args.domain_id),
                        node_name=args.node_name)
    ros_conf = ros_session_config(args)
    heedful_session = open_session(args, stop, "heedful ros2")
    inbox: Inbox[tuple[topics.Topic, Decoded]] = Inbox()
    published = rejected = 0
    with heedful_session, zenoh.open(ros_conf) as ros_session:
        tokens = [ros_session.liveliness().declare_token(t) for t in bridge.tokens(rmw_zenoh.session_id(ros_session))]
        publishers = {topic: ros_session.declare_publisher(ros.key) for topic, ros in bridge.topics.items()}
        for topic in bridge.topics:
            heedful_session.declare_subscriber(topic.key(robot_id), lambda s, topic=topic: inbox.put((topic, decode_sample(s))))
        for ros in bridge.topics.values():
            log.info("publishing %s (%s) on %s", ros.name, ros.type_name, ros.key)
        log.info("ros2 bridge ready for robot %s: node %s/%s, domain %d (%s)",
                 robot_id, bridge.namespace.rstrip("/"), bridge.node_name, bridge.domain_id, rmw_zenoh.PINNED)
        # As a systemd unit (heedful@ros2), like the services: ready now, then watchdog pings.
        systemd.notify("READY=1")
        systemd.watchdog(lambda: not heedful_session.is_closed() and not ros_session.is_closed(), stop)
        while not stop.is_set():
            item = inbox.get(timeout=0.1)
            if item is None:
                continue
            topic, got = item
            if got.msg is None:
                rejected += 1
                log.warning("dropped a bad message on %s: %s", got.key, got.error)
                continue
            sample = bridge.convert(topic, got.msg, time.time_ns())
            publishers[topic].put(sample.payload, attachment=sample.attachment)
            published += 1
        systemd.notify("STOPPING=1")
        for item in [*publishers.values(), *tokens]:
            item.undeclare()
    log.info("ros2 bridge stopped after %d messages (%d bad ones dropped)", published, rejected)
    return 0
