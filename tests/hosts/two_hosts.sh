#!/usr/bin/env bash
# Hosts in one machine: network namespaces on a bridge (a switch in a third namespace; real kernel interfaces and
# addresses, not loopback): mmt-controlled on one, mmt-master on the other, teleoperation end to end at 40 ms each way (the
# in-process emulator bound to the veth address; this kernel has no netem qdisc).
#   two_hosts.sh lan BIN SRC   qos/lan.xml: multicast discovery on the veth
#   two_hosts.sh wan BIN SRC   qos/wan.xml: no multicast route; discovery through `fastdds discovery` on the
#                              controlled host; --discovery-server on both
#   two_hosts.sh secure BIN SRC SECDIR   DDS Security (SECDIR from scripts/make-security.sh): the secured pair
#                              streams across the hosts while an unsecured master on the third host gets nothing
# Exit 0 when the scene, the objects, the poses and the operator/slave topics flowed; 77 (skipped) without
# CAP_NET_ADMIN or the ip tool; 1 otherwise, naming what did not flow. SECONDS_PER_RUN (default 12), DELAY_MS (40).
set -u
mode=${1:?lan|wan|secure}; bin=${2:?bin dir}; src=${3:?source dir}; sec=${4:-}
secs=${SECONDS_PER_RUN:-12}; delay=${DELAY_MS:-40}
tag=$$; c=mmtc$tag; m=mmtm$tag; s=mmts$tag; net=$((tag % 200 + 20))
ca=10.77.$net.1; ma=10.77.$net.2; sa=10.77.$net.3
skip() { echo "SKIPPED: $*"; exit 77; }
command -v ip >/dev/null || skip "no ip tool (iproute2)"
ip netns add $c 2>/dev/null || skip "cannot create network namespaces (needs CAP_NET_ADMIN: run as root)"
work=$(mktemp -d /tmp/mmt-hosts.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
  ip netns del $c 2>/dev/null; ip netns del $m 2>/dev/null; ip netns del $s 2>/dev/null
}
trap cleanup EXIT
ip netns add $m; ip netns add $s
ip -n $s link add br$tag type bridge 2>/dev/null || skip "cannot create a bridge in a namespace (kernel without bridge support)"
ip -n $s link set br$tag up
ip -n $s addr add $sa/24 dev br$tag
for h in c m; do
  ns=$c; [ $h = m ] && ns=$m
  ip link add v$h$tag netns $ns type veth peer name s$h$tag netns $s 2>/dev/null || skip "cannot create veth pairs"
  ip -n $s link set s$h$tag master br$tag; ip -n $s link set s$h$tag up
  ip -n $ns link set v$h$tag up; ip -n $ns link set lo up
done
ip -n $c addr add $ca/24 dev vc$tag; ip -n $m addr add $ma/24 dev vm$tag
netem=(); [ "$delay" -gt 0 ] && netem=(--netem "delay ${delay}ms $((delay / 20 + 1))ms")
case $mode in
  lan)
    ip -n $c route add 224.0.0.0/4 dev vc$tag; ip -n $m route add 224.0.0.0/4 dev vm$tag
    qos=$src/qos/lan.xml; cargs=(--interface $ca); margs=(--interface $ma) ;;
  wan)  # no multicast route at all: discovery must go through the server
    qos=$src/qos/wan.xml
    command -v fastdds >/dev/null || { echo "no fastdds CLI (package fastdds-tools) for the Discovery Server"; exit 1; }
    ip netns exec $c fastdds discovery -i 0 -l $ca -p 11811 >"$work/server.log" 2>&1 & pids+=($!)
    sleep 1
    cargs=(--interface $ca --discovery-server $ca:11811); margs=(--interface $ma --discovery-server $ca:11811) ;;
  secure)
    [ -f "$sec/master.xml" ] || { echo "no security files in '$sec' (scripts/make-security.sh DIR)"; exit 2; }
    ip -n $c route add 224.0.0.0/4 dev vc$tag; ip -n $m route add 224.0.0.0/4 dev vm$tag
    ip -n $s route add 224.0.0.0/4 dev br$tag
    qos=; cargs=(--qos "$sec/controlled.xml" --interface $ca); margs=(--qos "$sec/master.xml" --interface $ma)
    # The eavesdropper: an unsecured master on the third host, on the same domain and the LAN profile.
    ip netns exec $s "$bin/mmt-master" --qos "$src/qos/lan.xml" --interface $sa --duration $((secs + 3)) \
      --rt-priority 0 --summary-json "$work/rogue.json" >"$work/rogue.log" 2>&1 & pids+=($!) ;;
  *) echo "unknown mode $mode (lan|wan|secure)"; exit 2 ;;
esac
[ -n "$qos" ] && { cargs=(--qos "$qos" "${cargs[@]}"); margs=(--qos "$qos" "${margs[@]}"); }
ip netns exec $m "$bin/mmt-master" "${margs[@]}" "${netem[@]}" --duration $((secs + 3)) --rt-priority 0 \
  --sim-script push --stale-after 2 --summary-json "$work/master.json" >"$work/master.log" 2>&1 & mp=$!; pids+=($mp)
sleep 1
ip netns exec $c "$bin/mmt-controlled" "${cargs[@]}" "${netem[@]}" --duration $secs --scenario teleop \
  --summary-json "$work/controlled.json" >"$work/controlled.log" 2>&1; crc=$?
wait $mp; mrc=$?
sleep 1  # the eavesdropper's summary (it runs as long as the master)
python3 - "$work" "$crc" "$mrc" "$mode" <<'PY'
import json, os, sys
w, crc, mrc, mode = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
def load(n):
    try: return json.load(open(os.path.join(w, n)))
    except Exception: return {}
c, m = load('controlled.json'), load('master.json')
bad = []
if (crc, mrc) != ('0', '0'): bad.append(f"exit codes controlled {crc}, master {mrc}")
if not m.get('scene_received'): bad.append("no scene at the master")
if m.get('objects', 0) < 1: bad.append("no object at the master")
if m.get('poses_received', 0) < 100: bad.append(f"poses received {m.get('poses_received')}")
if m.get('slave_received', 0) < 100: bad.append(f"slave states received {m.get('slave_received')}")
if c.get('slave', {}).get('commands_received', 0) < 100: bad.append(f"commands at the slave {c.get('slave', {}).get('commands_received')}")
if mode == 'secure':
    r = load('rogue.json')
    if not r: bad.append("the unsecured master wrote no summary")
    elif r.get('poses_received', 0) > 0 or r.get('scene_received'): bad.append(f"the unsecured master received {r.get('poses_received')} poses")
age = m.get('pose_age_ms', {}).get('p50')
print(f"{mode}: poses {m.get('poses_received')}, slave states {m.get('slave_received')}, commands "
      f"{c.get('slave', {}).get('commands_received')}, pose age p50 {age} ms, model error final {m.get('model_error_final_mm')} mm")
if bad:
    print("FAILED: " + "; ".join(bad))
    for n in ('master.log', 'controlled.log', 'server.log'):
        p = os.path.join(w, n)
        if os.path.exists(p): print(f"--- {n}\n" + open(p).read()[-1500:])
    sys.exit(1)
PY
