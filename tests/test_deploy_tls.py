"""The secured deployment as deploy/README.md describes it: `heedful access` profiles over TLS.

One router, two robots, the gateway and the laptop, each logged in with its own
profile, on loopback. Every path the features need is delivered and every
forbidden one is blocked at the router (issue 32).
"""

from __future__ import annotations

import os
import shutil
import time
from collections.abc import Callable
from pathlib import Path

import pytest
import zenoh

from heedful.services.tools.access.__main__ import main as access_main
from heedful.services.tools.access.__main__ import profile
from heedful.shared import topics
from heedful.shared.bus import Inbox, zenoh_config

from .conftest import free_port, wait_for
from .test_deploy import make_certificates

CI = os.environ.get("CI") == "true"
ROBOTS = ("marty-1", "marty-2")


def _openssl() -> None:
    if shutil.which("openssl") is None:
        if CI:
            pytest.fail("openssl is needed for the TLS deployment test (install it: apt-get install openssl)")
        pytest.skip("openssl is not installed")


def test_every_key_that_crosses_machines_has_its_rules() -> None:
    """Derived from the topic table: a key published on one machine and consumed on another
    is put-allowed for its publisher and heard-allowed for its consumer, and nothing else."""
    config = profile(list(ROBOTS), router_password="a-router-password-long-enough")
    rules = {rule["id"]: rule for rule in config["access_control"]["rules"]}

    def allowed(user: str, suffix: str, key: str) -> bool:
        rule = rules.get(f"{user}-{suffix}")
        return rule is not None and any(zenoh.KeyExpr(k).includes(zenoh.KeyExpr(key)) for k in rule["key_exprs"])

    users = {"robot": "marty-1", "gateway": "gateway", "laptop": "laptop"}
    crossing = 0
    for topic in topics.TOPICS:
        key = topic.key("marty-1")
        sent_from, heard_on = topics.machines(topic.publishers), topics.machines(topic.consumers)
        if sent_from - heard_on or heard_on - sent_from:
            crossing += 1
        for machine, user in users.items():
            put = "teacher-controls" if machine == "laptop" else "put"
            if topic.queried:
                assert allowed(user, "ask", key) == (machine in sent_from), (topic.name, machine)
                assert allowed(user, "answer", key) == (machine in heard_on), (topic.name, machine)
            else:
                assert allowed(user, put, key) == (machine in sent_from), (topic.name, machine)
                assert allowed(user, "hear", key) == (machine in heard_on), (topic.name, machine)
    for name in ("quiz/ask", "engagement/pending", "gateway/reply", "gateway/prepared"):
        service, _, topic_name = name.partition("/")
        assert allowed("gateway", "hear" if service != "gateway" else "put", f"heedful/marty-1/{name}"), name
    assert crossing >= 10
    # A robot hears nothing of another robot's, and puts nothing under it.
    assert not allowed("marty-1", "hear", topics.TRIGGER.key("marty-2"))
    assert not allowed("marty-1", "put", topics.OBSERVATION.key("marty-2"))


@pytest.fixture
def deployment(tmp_path: Path):
    """`heedful access` over TLS, the router up on a free loopback port; yields a login per user."""
    _openssl()
    tls = tmp_path / "tls"
    tls.mkdir()
    make_certificates(tls)
    out = tmp_path / "access"
    assert access_main(["--robots", *ROBOTS, "--out", str(out), "--host", "localhost", "--tls", str(tls),
                        "--credentials", str(out / "credentials.txt")]) == 0
    endpoint = f"tls/localhost:{free_port()}"
    opened: list[zenoh.Session] = []

    def login(user: str) -> zenoh.Session:
        session = zenoh.open(zenoh_config(out / f"{user}.json5", connect=[endpoint]))
        opened.append(session)
        return session

    with zenoh.open(zenoh_config(out / "router.json5", listen=[endpoint])):
        yield login
        for session in opened:
            session.close()


def received(session: zenoh.Session, key: str) -> Inbox[str]:
    inbox: Inbox[str] = Inbox()
    session.declare_subscriber(key, lambda sample: inbox.put(str(sample.key_expr)))
    return inbox


def delivered(put: Callable[[], None], inbox: Inbox[str], what: str) -> None:
    wait_for(lambda: put() or inbox.get(0.2), timeout=10, what=what)


def test_the_profiles_deliver_every_needed_path_and_block_every_forbidden_one(deployment) -> None:
    robot1, robot2, gateway, laptop = (deployment(user) for user in (*ROBOTS, "gateway", "laptop"))
    # Only who may put on a key is tested here, so any bytes do; the services' own tests decode.
    payload = b"heedful"

    # trigger -> response, pending -> prepared, quiz/ask -> gateway/reply
    for asked, answered in ((topics.TRIGGER, topics.RESPONSE), (topics.PENDING, topics.PREPARED),
                            (topics.QUESTION_REQUEST, topics.QUESTION_REPLY)):
        at_gateway = received(gateway, asked.every_robot())
        # The robot's publisher learns that the gateway listens (the quiz waits for its first listener so).
        publisher = robot1.declare_publisher(asked.key("marty-1"))
        wait_for(lambda publisher=publisher: publisher.matching_status.matching, timeout=10,
                 what=f"{asked.name}'s publisher to match the gateway")
        delivered(lambda asked=asked: robot1.put(asked.key("marty-1"), payload), at_gateway, f"{asked.name} at the gateway")
        at_robot = received(robot1, answered.key("marty-1"))
        delivered(lambda answered=answered: gateway.put(answered.key("marty-1"), payload), at_robot, f"{answered.name} at the robot")
    # the laptop's pause and estop
    controls = received(robot1, "heedful/marty-1/**")
    for key in (topics.QUIZ_PAUSE.key("marty-1"), topics.ESTOP.key("marty-1")):
        wait_for(lambda key=key: laptop.put(key, payload) or controls.get(0.2) == key, timeout=10, what=f"{key} from the laptop")
    # the laptop asks a robot's service how it is
    robot1.declare_queryable(topics.info_key("marty-1", "quiz"), lambda query: query.reply(topics.info_key("marty-1", "quiz"), payload))
    wait_for(lambda: any(r.ok is not None for r in laptop.get(topics.info_key("marty-1", "quiz"), timeout=1.0)), timeout=10,
             what="the quiz's info answered to the laptop")
    # the laptop watches every robot
    watched = received(laptop, topics.robot_keys())
    delivered(lambda: robot2.put(topics.OBSERVATION.key("marty-2"), payload), watched, "marty-2 on the laptop")

    # Forbidden: each put below is dropped at the router. The listeners are sessions of
    # their own (a session hears its own puts without the router).
    robot2_hears = received(deployment("marty-2"), "heedful/marty-2/**")
    gateway_hears = received(deployment("gateway"), "heedful/**")
    robot1_hears = received(deployment("marty-1"), "heedful/marty-1/**")
    time.sleep(0.3)  # the new subscriptions reach the router (nothing is expected on them)
    for inbox in (robot2_hears, gateway_hears, robot1_hears, watched, controls):
        while inbox.get(0.05) is not None:
            pass
    forbidden = [
        # a robot as another robot
        (robot1, topics.OBSERVATION.key("marty-2")), (robot1, topics.ENGAGEMENT_SAY.key("marty-2")),
        (robot1, topics.TRIGGER.key("marty-2")), (robot1, topics.QUIZ_PAUSE.key("marty-2")),
        # the laptop or the gateway putting triggers or say requests
        *((sender, topic.key("marty-1")) for sender in (laptop, gateway)
          for topic in (topics.TRIGGER, topics.ENGAGEMENT_SAY, topics.QUIZ_SAY, topics.STOP_SPEECH)),
        # a robot forging the gateway's keys, for itself or another robot
        (robot2, topics.RESPONSE.key("marty-2")), (robot2, topics.QUESTION_REPLY.key("marty-2")),
        (robot2, topics.PREPARED.key("marty-2")), (robot2, topics.QUESTION_REPLY.key("marty-1")),
        (robot2, topics.error_topic("gateway").key("gateway")),
    ]
    for _ in range(5):
        for sender, key in forbidden:
            sender.put(key, payload)
    # What is allowed still arrives after them: the router was passing messages meanwhile.
    marker = topics.OBSERVATION.key("marty-2")
    delivered(lambda: robot2.put(marker, payload), watched, "marty-2's own message after the forgeries")
    time.sleep(0.5)
    leaked = [key for inbox in (robot2_hears, gateway_hears, robot1_hears) for key in iter(lambda i=inbox: i.get(0.05), None)]
    assert [key for key in leaked if key != marker] == []
    assert marker in leaked  # robot2 hears its own keys: the inboxes above were listening
