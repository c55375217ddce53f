#!/usr/bin/env python3
"""Prints the text of every <text> element of an SVG file, one per line.

Exits 1 (with the parser's message) when the file is not well-formed XML or
not an SVG document, so a test learns both facts from one run."""
import sys
import xml.etree.ElementTree as ET

SVG = "{http://www.w3.org/2000/svg}"

try:
    root = ET.parse(sys.argv[1]).getroot()
except ET.ParseError as e:
    print(f"not well-formed XML: {e}", file=sys.stderr)
    sys.exit(1)
if root.tag != SVG + "svg":
    print(f"root element is {root.tag}, not svg", file=sys.stderr)
    sys.exit(1)
for t in root.iter(SVG + "text"):
    print("".join(t.itertext()))
