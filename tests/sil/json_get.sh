# tests/sil/json_get.sh — sourced by the script tests (needs python3, in DEB_PKGS).
#
#   json_get FILE KEY   prints the value of the top-level KEY of the JSON object in FILE as the
#                       file writes it: a number's own digits (0.0100 stays 0.0100), a string
#                       without its quotes, true / false / null, an array or object as compact
#                       JSON. Prints nothing with status 1 when FILE is missing or has no KEY;
#                       status 2 and a message on stderr when FILE is not JSON.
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
except ValueError as e:
    print("json_get: %s: not JSON (%s)" % (path, e), file=sys.stderr)
    sys.exit(2)
if not isinstance(doc, dict) or key not in doc:
    sys.exit(1)
v = doc[key]
if isinstance(v, (list, dict)):
    v = json.dumps(json.loads(text)[key], separators=(",", ":"))
elif not isinstance(v, str):
    v = json.dumps(v)
print(v)
' "$1" "$2"
}
