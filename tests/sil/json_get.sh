# tests/sil/json_get.sh — sourced by the script tests (needs python3, in DEB_PKGS).
#
#   json_get FILE PATH  prints the value at PATH in the JSON document in FILE as the file writes
#                       it: a number's own digits (0.0100 stays 0.0100), a string without its
#                       quotes, true / false / null, an array or object as compact JSON.
#                       PATH is a top-level key (as the file spells it), or keys and array
#                       indexes joined by dots: counters.missed_sync, buses.2.err_frames, and
#                       '*' for every element of an array, one value a line: 'buses.*.bus_off'.
#                       Prints nothing with status 1 when FILE is missing or PATH is not there
#                       (under '*': in any element); status 2 and a message on stderr when FILE
#                       is not JSON.
json_get() {
  python3 -c '
import json, sys
path, key = sys.argv[1], sys.argv[2]
try:
    with open(path) as f:
        text = f.read()
except OSError:
    sys.exit(1)
try:
    doc = json.loads(text, parse_float=str, parse_int=str)
    raw = json.loads(text)
except ValueError as e:
    print("json_get: %s: not JSON (%s)" % (path, e), file=sys.stderr)
    sys.exit(2)

def walk(node, rnode, parts):
    """(as written, as parsed) pairs at parts below node; LookupError when one is missing"""
    if not parts:
        return [(node, rnode)]
    p, rest = parts[0], parts[1:]
    if isinstance(node, dict):
        return walk(node[p], rnode[p], rest)
    if isinstance(node, list) and p == "*":
        return [v for a, b in zip(node, rnode) for v in walk(a, b, rest)]
    if isinstance(node, list) and p.isdigit():
        return walk(node[int(p)], rnode[int(p)], rest)
    raise LookupError(p)

if not isinstance(doc, dict):
    sys.exit(1)
parts = [key] if key in doc else key.split(".")
try:
    found = walk(doc, raw, parts)
except LookupError:
    sys.exit(1)
for v, r in found:
    if isinstance(v, (list, dict)):
        v = json.dumps(r, separators=(",", ":"))
    elif not isinstance(v, str):
        v = json.dumps(v)
    print(v)
' "$1" "$2"
}

#   json_without FILE REGEX  every top-level key of the JSON object in FILE but those REGEX
#                       matches whole (Python re), one "key value" a line in the file's order, the
#                       value as json_get prints it: to compare two results files but for some
#                       keys. Status 1 when FILE is missing, 2 with a message when it is not JSON.
json_without() {
  python3 -c '
import json, re, sys
path, drop = sys.argv[1], re.compile(sys.argv[2])
try:
    with open(path) as f:
        text = f.read()
except OSError:
    sys.exit(1)
try:
    doc = json.loads(text, parse_float=str, parse_int=str)
    raw = json.loads(text)
except ValueError as e:
    print("json_without: %s: not JSON (%s)" % (path, e), file=sys.stderr)
    sys.exit(2)
if not isinstance(doc, dict):
    sys.exit(1)
for k, v in doc.items():
    if drop.fullmatch(k):
        continue
    if isinstance(v, (list, dict)):
        v = json.dumps(raw[k], separators=(",", ":"))
    elif not isinstance(v, str):
        v = json.dumps(v)
    print("%s %s" % (k, v))
' "$1" "$2"
}
