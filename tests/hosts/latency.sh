#!/usr/bin/env bash
# mmt-bench-latency between two network namespaces joined by a veth pair, beside its loopback figures in the same
# run: latency.sh BIN [bench options...]. Exit 77 (skipped) without CAP_NET_ADMIN.
set -u
bin=${1:?bin dir}; shift
tag=$$; a=mmtla$tag; b=mmtlb$tag; net=$((tag % 200 + 20))
command -v ip >/dev/null || { echo "SKIPPED: no ip tool"; exit 77; }
ip netns add $a 2>/dev/null || { echo "SKIPPED: cannot create network namespaces (needs CAP_NET_ADMIN)"; exit 77; }
trap 'ip netns del $a 2>/dev/null; ip netns del $b 2>/dev/null' EXIT
ip netns add $b
ip link add la$tag netns $a type veth peer name lb$tag netns $b 2>/dev/null || { echo "SKIPPED: cannot create veth pairs"; exit 77; }
ip -n $a addr add 10.78.$net.1/24 dev la$tag; ip -n $b addr add 10.78.$net.2/24 dev lb$tag
for n in $a $b; do ip -n $n link set lo up; done
ip -n $a link set la$tag up; ip -n $b link set lb$tag up
ip -n $a route add 224.0.0.0/4 dev la$tag; ip -n $b route add 224.0.0.0/4 dev lb$tag
"$bin/mmt-bench-latency" --hosts "$a:10.78.$net.1,$b:10.78.$net.2" "$@"
