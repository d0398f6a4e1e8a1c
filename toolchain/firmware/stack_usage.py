#!/usr/bin/env python3
"""Worst-case stack depth from GCC's -fcallgraph-info=su files (.ci, one per translation unit).

usage: stack_usage.py <dir with .ci files> <root function, e.g. main>
Prints the deepest call chain from the root with each frame (from -fstack-usage) and the total.
Functions without a frame size (newlib's libm/mem* routines, compiled elsewhere) count as 0 bytes
and are listed: the runtime high-water mark (stack painting in startup.c) covers them.
Exit code 1 if a frame is dynamic or the graph has a cycle (then there is no static bound)."""
import glob
import os
import re
import sys

node_re = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
edge_re = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
size_re = re.compile(r'(\d+) bytes \((\w+)')


def key(title):
    # Local (static) functions are titled "file:symbol"; calls name the symbol.
    return title.rsplit(':', 1)[-1]


def main():
    directory, root = sys.argv[1], sys.argv[2]
    frames, labels, calls = {}, {}, {}
    for path in glob.glob(os.path.join(directory, '**', '*.ci'), recursive=True):
        with open(path) as f:
            text = f.read()
        for title, label in node_re.findall(text):
            m = size_re.search(label)
            name = key(title)
            labels.setdefault(name, label.split('\\n')[0])
            if m:
                frames[name] = (int(m.group(1)), m.group(2))
        for src, dst in edge_re.findall(text):
            calls.setdefault(key(src), set()).add(key(dst))
    unknown, dynamic = set(), set()
    memo, active = {}, set()

    def depth(name):
        if name in memo:
            return memo[name]
        if name in active:
            raise RuntimeError('recursion through ' + labels.get(name, name))
        active.add(name)
        size, kind = frames.get(name, (0, 'unknown'))
        if kind == 'unknown':
            unknown.add(labels.get(name, name))
        elif kind != 'static':
            dynamic.add(labels.get(name, name))
        best, best_chain = 0, []
        for callee in sorted(calls.get(name, ())):
            d, chain = depth(callee)
            if d > best:
                best, best_chain = d, chain
        active.discard(name)
        memo[name] = (size + best, [(name, size)] + best_chain)
        return memo[name]

    try:
        total, chain = depth(root)
    except RuntimeError as error:
        print('no static bound:', error)
        return 1
    print('worst static stack depth from %s: %d bytes' % (root, total))
    for name, size in chain:
        print('  %6d  %s' % (size, labels.get(name, name)[:110]))
    if unknown:
        print('frames not known statically (counted as 0): ' + ', '.join(sorted(unknown)))
    if dynamic:
        print('dynamic frames: ' + ', '.join(sorted(dynamic)))
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
