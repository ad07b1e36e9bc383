"""The fleet's DDS Security documents: governance (protection kinds) and one permissions grant per
identity (who may publish and subscribe what, in which partitions). Topic and partition names come
from build/bin/fleet_constants.json (common/dds/topic_names.hpp), through `names`.

Fast DDS 2.9.1's access control decides on the FIRST allow_rule whose publish (or subscribe) list
names the topic, and checks the entity's partitions against every partition of that rule's
publish (subscribe) lists: so each rule here holds one topic expression with its partitions only.
"""
import html

# What the project's tools may do when they join a secured fleet (their own identities).
# flotilla-dds-pingpong's two ends talk on their own topics, never on the fleet's.
TOOL_GRANTS = {
    "dds_ping": {"publish": [("ping", "ping")], "subscribe": [("pong", "pong")]},
    "dds_pong": {"publish": [("pong", "pong")], "subscribe": [("ping", "ping")]},
}

GOVERNANCE = """<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>{domains}</domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>{rtps}</rtps_protection_kind>
      <topic_access_rules>
{topic_rules}      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"""


TOPIC_RULE = """        <topic_rule>
          <topic_expression>{expression}</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>{metadata}</metadata_protection_kind>
          <data_protection_kind>{data}</data_protection_kind>
        </topic_rule>
"""

PROTECTION_KINDS = ("NONE", "SIGN", "ENCRYPT")


def state_topic_expressions(names):
    """The fleet's high-rate state streams (NavState, SensorState, ActuatorCommand: best effort in
    real time), whose topic rule may protect the metadata differently (tools/security/README.md)."""
    topics = names["topics"]
    return [topics["nav"], topics["sensor_prefix"] + "*", topics["actuator_prefix"] + "*"]


def governance_xml(domains, rtps_protection, metadata_protection="ENCRYPT", data_protection="ENCRYPT",
                   state_topics=(), state_metadata_protection="NONE"):
    """The governance of `domains`: rtps_protection_kind; a topic rule for each of `state_topics`
    (topic expressions) with state_metadata_protection and data_protection; then one for every other
    topic with metadata_protection and data_protection. Fast DDS takes the first rule that matches.
    Each kind one of PROTECTION_KINDS (tools/security/README.md says why the defaults)."""
    for kind in (rtps_protection, metadata_protection, data_protection, state_metadata_protection):
        if kind not in PROTECTION_KINDS:
            raise ValueError("protection kind %r is not one of %s" % (kind, ", ".join(PROTECTION_KINDS)))
    ids = "".join("<id>%d</id>" % int(d) for d in sorted(set(domains)))
    rules = "".join(TOPIC_RULE.format(expression=html.escape(e), metadata=state_metadata_protection, data=data_protection)
                    for e in state_topics)
    rules += TOPIC_RULE.format(expression="*", metadata=metadata_protection, data=data_protection)
    return GOVERNANCE.format(domains=ids, rtps=rtps_protection, topic_rules=rules)


def fleet_grants(names, vessels, domain, tool_domain):
    """{identity: {"domain": id, "publish": [(topic, partition)], "subscribe": [(topic, partition)]}}
    of a fleet on `domain`; the tools' grants are for `tool_domain` (flotilla-dds-pingpong runs on
    the next domain, beside the fleet)."""
    t, p = names["topics"], names["partitions"]
    grants = {
        "plant": {"publish": [(t["sensor_prefix"] + "*", p["plant"]), (t["truth"], p["plant"]),
                              (t["truth_replay"], p["plant"])],
                  "subscribe": [(t["actuator_prefix"] + "*", p["any_vessel"]), (t["formation"], p["gateway"]),
                                (t["truth_replay_request"], p["gateway"])]},
        "gateway": {"publish": [(t["formation"], p["gateway"]), (t["truth_replay_request"], p["gateway"])],
                    "subscribe": [(t["truth"], p["plant"]), (t["truth_replay"], p["plant"]),
                                  (t["telemetry"], p["any_vessel"]), (t["nav"], p["any_vessel"])]},
    }
    for k in range(1, vessels + 1):
        own = p["vessel_prefix"] + str(k)
        grants["vessel_%d" % k] = {
            "publish": [(t["nav"], own), (t["telemetry"], own), (t["actuator_prefix"] + str(k), own)],
            "subscribe": [(t["sensor_prefix"] + str(k), p["plant"]), (t["nav"], p["any_vessel"]),
                          (t["formation"], p["gateway"])]}
    for grant in grants.values():
        grant["domain"] = int(domain)
    for tool, grant in TOOL_GRANTS.items():
        grants[tool] = {kind: [(t[topic], p[partition]) for topic, partition in rules] for kind, rules in grant.items()}
        grants[tool]["domain"] = int(tool_domain)
    return grants


def _rule(kind, topic, partition, domain):
    return ("      <allow_rule>\n        <domains><id>%d</id></domains>\n        <%s>\n"
            "          <topics><topic>%s</topic></topics>\n"
            "          <partitions><partition>%s</partition></partitions>\n        </%s>\n      </allow_rule>\n"
            % (domain, kind, html.escape(topic), html.escape(partition), kind))


def permissions_xml(identity, subject, grant):
    rules = "".join(_rule(kind, topic, partition, grant["domain"])
                    for kind in ("publish", "subscribe") for topic, partition in grant[kind])
    return ("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
            "     xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
            "omg_shared_ca_permissions.xsd\">\n  <permissions>\n"
            "    <grant name=\"%s\">\n      <subject_name>%s</subject_name>\n"
            "      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-12-31T23:59:59</not_after>"
            "</validity>\n%s      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n"
            % (html.escape(identity), html.escape(subject), rules))
