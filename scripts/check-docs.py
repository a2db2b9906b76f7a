#!/usr/bin/env python3
"""Checks that every relative link in README.md and docs/*.md resolves: a file link names a file of the clone,
and an anchor (#section, in the same page or another .md page) names a heading of that page, slugged as GitHub
slugs them. Also refuses paths outside the clone (../shared and the like) in the pages' text.

    python3 scripts/check-docs.py          # exit 0: every link resolves; 1: each broken link printed
"""
import glob
import os
import re
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
LINK = re.compile(r'!?\[(?:[^\]\\]|\\.)*\]\(([^)\s]+)(?:\s+"[^"]*")?\)')


def slug(heading):
    """GitHub's anchor for a heading: lower case, markup and punctuation dropped, spaces to hyphens."""
    text = re.sub(r'\[([^\]]*)\]\([^)]*\)', r'\1', heading)  # a link in a heading keeps its text
    text = re.sub(r'[`*_]', '', text).strip().lower()
    text = re.sub(r'[^\w\- ]', '', text)
    return text.replace(' ', '-')


def lines_outside_fences(text):
    fence = None
    for number, line in enumerate(text.split('\n'), 1):
        marker = re.match(r'^\s*(```|~~~)', line)
        if marker:
            fence = None if fence == marker.group(1) else (fence or marker.group(1))
            continue
        if fence is None:
            yield number, line


def anchors(path):
    seen, found = {}, set()
    with open(path, encoding='utf-8') as f:
        text = f.read()
    for _, line in lines_outside_fences(text):
        m = re.match(r'^#{1,6}\s+(.*?)\s*#*\s*$', line)
        if m:
            s = slug(m.group(1))
            n = seen.get(s, 0)
            seen[s] = n + 1
            found.add(s if n == 0 else f'{s}-{n}')
        for a in re.findall(r'<a\s+(?:name|id)="([^"]+)"', line):
            found.add(a)
    return found


def main():
    pages = [os.path.join(ROOT, 'README.md')] + sorted(glob.glob(os.path.join(ROOT, 'docs', '*.md')))
    cache, bad, links = {}, [], 0
    for page in pages:
        with open(page, encoding='utf-8') as f:
            text = f.read()
        name = os.path.relpath(page, ROOT)
        for number, line in enumerate(text.split('\n'), 1):
            if re.search(r'\.\./shared|(?<![\w.])shared/(data|checks)', line):
                bad.append(f'{name}:{number}: a path outside the clone: {line.strip()[:100]}')
        for number, line in lines_outside_fences(text):
            line = re.sub(r'`[^`]*`', '', line)  # code spans are not links
            for target in LINK.findall(line):
                if re.match(r'^[a-z][a-z0-9+.-]*:', target):  # http:, https:, mailto: are not checked
                    continue
                links += 1
                path, _, anchor = target.partition('#')
                dest = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
                where = f'{name}:{number}: {target}'
                if not dest.startswith(ROOT + os.sep) and dest != ROOT:
                    bad.append(f'{where}: leaves the clone')
                    continue
                if not os.path.exists(dest):
                    bad.append(f'{where}: no such file')
                    continue
                if anchor:
                    if not dest.endswith('.md'):
                        bad.append(f'{where}: an anchor into a file that is not Markdown')
                        continue
                    if dest not in cache:
                        cache[dest] = anchors(dest)
                    if anchor not in cache[dest]:
                        bad.append(f'{where}: no heading #{anchor} in {os.path.relpath(dest, ROOT)}')
    for b in bad:
        print(b)
    print(f'{len(pages)} pages, {links} relative links: ' + ('all resolve' if not bad else f'{len(bad)} problems'))
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
