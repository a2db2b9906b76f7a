#!/usr/bin/env python3
"""Prints the tests ctest skipped, each with the reason the test gave, from ctest's JUnit file (test.sh calls it).

A GoogleTest skip's reason is the message after its "Skipped" line; a script's (exit 77) its last line of output.
Skipped tests are counted apart so that a run that skipped half the suite never reads as a clean pass.
"""
import sys
import xml.etree.ElementTree as ET


def reason(out: str) -> str:
    lines = [line.strip() for line in out.splitlines()]
    for i, line in enumerate(lines):
        if line.endswith("Skipped") and i + 1 < len(lines) and lines[i + 1]:
            return lines[i + 1]
    for line in reversed(lines):
        if line and not line.startswith("[") and "SKIPPED" not in line:
            return line
    return "(no reason printed)"


def main(path: str) -> int:
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        print(f"test-skips: cannot read {path}: {e}", file=sys.stderr)
        return 2
    skipped, ran = [], 0
    for case in root.iter("testcase"):
        status = case.get("status", "")
        if case.find("skipped") is not None or status in ("skipped", "notrun", "disabled"):
            out = case.findtext("system-out") or ""
            skipped.append((case.get("name", "?"), reason(out)))
        else:
            ran += 1
    print(f"\ntests run: {ran}, skipped: {len(skipped)}")
    for name, why in skipped:
        print(f"  skipped {name}: {why[:200]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]) if len(sys.argv) == 2 else 2)
