#!/usr/bin/env node
// Reads an MCAP file that `fjr run --record` wrote, with readers fjr did not write: @mcap/core
// (the stream reader for every record, the indexed reader for the summary, its CRC and the
// metadata), @foxglove/crc for the data section's CRC, @foxglove/rosmsg to parse each
// ros2msg schema and @foxglove/rosmsg2-serialization to decode each CDR message. Then it
// compares every message with trace.csv (row k = step k; values compared as doubles, which
// parseFloat of a 17-digit number gives back exactly).
//
// usage: node check.js FILE.mcap TRACE.csv NAMESPACE
// Prints the file size, the message count of every topic and the first and last time stamps;
// exit 0 if everything matches, 1 otherwise.
"use strict";
const fs = require("fs");
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");
const { crc32 } = require("@foxglove/crc");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");

async function main() {
  const [file, tracePath, ns] = process.argv.slice(2);
  if (!file || !tracePath || !ns) {
    console.error("usage: node check.js FILE.mcap TRACE.csv NAMESPACE");
    return 2;
  }
  const fails = [];
  const fail = (m) => { if (fails.length < 20) fails.push(m); };
  const buf = new Uint8Array(fs.readFileSync(file));
  console.log(`file: ${file}, ${buf.length} bytes`);

  // Every record, front to back.
  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(buf);
  const schemas = new Map(), channels = new Map(), byTopic = new Map(), kinds = {};
  let header;
  for (let r; (r = stream.nextRecord()); ) {
    kinds[r.type] = (kinds[r.type] || 0) + 1;
    if (r.type === "Header") header = r;
    else if (r.type === "Schema" && !schemas.has(r.id)) schemas.set(r.id, r);
    else if (r.type === "Channel" && !channels.has(r.id)) channels.set(r.id, r);
    else if (r.type === "Message") {
      const c = channels.get(r.channelId);
      if (!c) { fail(`message on unknown channel ${r.channelId}`); continue; }
      if (!byTopic.has(c.topic)) byTopic.set(c.topic, []);
      byTopic.get(c.topic).push(r);
    }
  }
  if (!stream.done()) fail("the stream reader did not reach the end of the file");
  console.log("records: " + Object.entries(kinds).map(([k, n]) => `${k} ${n}`).join(", "));
  if (!header || header.profile !== "ros2") fail(`profile ${header && header.profile}, expected ros2`);

  // The summary (the indexed reader checks the Footer's summary CRC) and the data section CRC.
  const indexed = await McapIndexedReader.Initialize({
    readable: {
      size: async () => BigInt(buf.length),
      read: async (offset, length) => buf.subarray(Number(offset), Number(offset + length)),
    },
  });
  const dataCrc = crc32(buf.subarray(0, Number(indexed.dataEndOffset)));
  if (indexed.dataSectionCrc !== dataCrc)
    fail(`data section CRC ${indexed.dataSectionCrc}, computed ${dataCrc}`);
  const st = indexed.statistics;
  let total = 0;
  for (const list of byTopic.values()) total += list.length;
  if (!st) fail("no Statistics record");
  else {
    if (st.messageCount !== BigInt(total)) fail(`statistics: ${st.messageCount} messages, read ${total}`);
    for (const [id, n] of st.channelMessageCounts) {
      const c = indexed.channelsById.get(id);
      const got = c && byTopic.has(c.topic) ? byTopic.get(c.topic).length : 0;
      if (BigInt(got) !== n) fail(`statistics: channel ${id} has ${n} messages, read ${got}`);
    }
  }
  let summaryJson;
  for await (const m of indexed.readMetadata({ name: "fjr" })) summaryJson = m.metadata.get("summary.json");
  if (!summaryJson) fail("no metadata record fjr with summary.json");
  else console.log(`metadata fjr: summary.json, status ${JSON.parse(summaryJson).status}`);

  // Decode every message with its channel's schema.
  const readers = new Map();
  for (const [id, s] of schemas) {
    if (s.encoding !== "ros2msg") fail(`schema ${s.name}: encoding ${s.encoding}`);
    readers.set(id, new MessageReader(parse(new TextDecoder().decode(s.data), { ros2: true })));
  }
  const decoded = new Map();
  for (const [topic, list] of byTopic) {
    const c = list.length ? channels.get(list[0].channelId) : undefined;
    if (c.messageEncoding !== "cdr") fail(`${topic}: message encoding ${c.messageEncoding}`);
    const reader = readers.get(c.schemaId);
    decoded.set(topic, list.map((m) => {
      const v = reader.readMessage(m.data);
      if (reader.lastReadHadTrailingBytes()) fail(`${topic}: trailing bytes after a message`);
      return { v, t: m.logTime, p: m.publishTime };
    }));
  }

  // Against trace.csv.
  const lines = fs.readFileSync(tracePath, "utf8").trim().split("\n");
  const cols = lines[0].split(",");
  const rows = lines.slice(1).map((l) => {
    const f = l.split(","), r = {};
    cols.forEach((k, i) => { r[k] = parseFloat(f[i]); });
    return r;
  });
  const topic = (n) => (ns === "/" ? "" : ns) + "/" + n;
  const want = [topic("joint_states"), topic("effort_controller/commands"), topic("reference"), topic("errors")];
  const same = (a, b) => a === b || (Number.isNaN(a) && Number.isNaN(b));
  for (const t of want) {
    const d = decoded.get(t) || [];
    const first = d.length ? d[0].t : undefined, last = d.length ? d[d.length - 1].t : undefined;
    console.log(`${t}: ${d.length} messages (trace.csv: ${rows.length} rows), first ${first} ns, last ${last} ns`);
    if (d.length !== rows.length) fail(`${t}: ${d.length} messages, trace.csv has ${rows.length} rows`);
  }
  const h = rows.length > 1 ? rows[1].t - rows[0].t : 0;
  for (let k = 0; k < rows.length; ++k) {
    const r = rows[k];
    const js = (decoded.get(want[0]) || [])[k], cmd = (decoded.get(want[1]) || [])[k];
    const ref = (decoded.get(want[2]) || [])[k], err = (decoded.get(want[3]) || [])[k];
    if (!js || !cmd || !ref || !err) break;
    // The stamp is t_k in integer nanoseconds; trace.csv's t is the same time as a double.
    const ns_t = Math.round(r.t * 1e9);
    for (const [name, m] of [["joint_states", js], ["commands", cmd], ["reference", ref], ["errors", err]])
      if (Math.abs(Number(m.t) - ns_t) > 1 || m.t !== m.p) fail(`row ${k}: ${name} log time ${m.t}, t = ${r.t}`);
    const s = js.v.header.stamp;
    if (BigInt(s.sec) * 1000000000n + BigInt(s.nanosec) !== js.t) fail(`row ${k}: header stamp differs from the log time`);
    const jv = js.v;
    if (jv.name.join() !== "link,motor" ||
        !same(jv.position[0], r.x1) || !same(jv.velocity[0], r.x2) ||
        !same(jv.position[1], r.x3) || !same(jv.velocity[1], r.x4) ||
        !Number.isNaN(jv.effort[0]) || !same(jv.effort[1], r.u))
      fail(`row ${k}: joint_states ${JSON.stringify(jv)} differs from trace.csv`);
    if (cmd.v.data.length !== 1 || !same(cmd.v.data[0], r.u)) fail(`row ${k}: command differs`);
    if (ref.v.name.join() !== "link" || !same(ref.v.position[0], r.x_d)) fail(`row ${k}: reference differs`);
    if (err.v.data.length !== 4 || !same(err.v.data[0], r.e1) || !same(err.v.data[1], r.e2) ||
        !same(err.v.data[2], r.e3) || !same(err.v.data[3], r.e4))
      fail(`row ${k}: errors differ`);
  }
  void h;
  for (const f of fails) console.log("FAIL: " + f);
  if (!fails.length) console.log(`ok: ${total} messages decoded, every one equal to trace.csv`);
  return fails.length ? 1 : 0;
}

main().then((c) => process.exit(c), (e) => { console.log("FAIL: " + (e && e.stack || e)); process.exit(1); });
