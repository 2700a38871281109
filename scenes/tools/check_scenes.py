#!/usr/bin/env python3
"""Checks scene files against docs/scene-schema.json (JSON Schema draft 2020-12).

    python3 scenes/tools/check_scenes.py [--blot PATH] [--builtin] [FILE ...]

Without FILE arguments every scenes/*.json is checked. The `jsonschema` package is used when
it is installed; otherwise (or with --builtin) a small built-in validator that knows the
keywords the Blot schema uses. With --blot PATH each file is also loaded with `PATH info`,
which applies the rules a schema cannot express (unique ids, tree depth, bend limits, ...).
Exit status 0 when every file passes. Stdlib only apart from the optional jsonschema.
"""
import glob
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
SCHEMA = os.path.join(REPO, "docs", "scene-schema.json")


# ---- a minimal draft 2020-12 validator (the keywords docs/scene-schema.json uses) -------------

def _type_ok(value, t):
    if t == "object":
        return isinstance(value, dict)
    if t == "array":
        return isinstance(value, list)
    if t == "string":
        return isinstance(value, str)
    if t == "boolean":
        return isinstance(value, bool)
    if t == "null":
        return value is None
    if t == "number":
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if t == "integer":
        return (isinstance(value, int) and not isinstance(value, bool)) or (
            isinstance(value, float) and value.is_integer())
    raise ValueError("unsupported type " + t)


def _equal(a, b):
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == b
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    return a == b


class MiniValidator:
    HANDLED = {"$schema", "$id", "$defs", "title", "description", "default", "$ref", "type",
               "const", "enum", "properties", "required", "additionalProperties", "items",
               "prefixItems", "minItems", "maxItems", "minimum", "maximum", "exclusiveMinimum",
               "exclusiveMaximum", "allOf", "anyOf", "oneOf", "not", "if", "then", "else"}

    def __init__(self, schema):
        self.root = schema

    def resolve(self, ref):
        if not ref.startswith("#/"):
            raise ValueError("only local $ref is supported: " + ref)
        node = self.root
        for part in ref[2:].split("/"):
            node = node[part.replace("~1", "/").replace("~0", "~")]
        return node

    def errors(self, value, schema=None, path="$"):
        schema = self.root if schema is None else schema
        if schema is True:
            return []
        if schema is False:
            return [path + ": no value is allowed here"]
        unknown = set(schema) - self.HANDLED
        if unknown:
            raise ValueError("the built-in validator does not know " + ", ".join(sorted(unknown)))
        errs = []
        if "$ref" in schema:
            errs += self.errors(value, self.resolve(schema["$ref"]), path)
        if "type" in schema:
            types = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
            if not any(_type_ok(value, t) for t in types):
                return errs + ["%s: expected %s" % (path, " or ".join(types))]
        if "const" in schema and not _equal(value, schema["const"]):
            errs.append("%s: must be %s" % (path, json.dumps(schema["const"])))
        if "enum" in schema and not any(_equal(value, e) for e in schema["enum"]):
            errs.append("%s: must be one of %s" % (path, json.dumps(schema["enum"])))
        if _type_ok(value, "number"):
            if "minimum" in schema and value < schema["minimum"]:
                errs.append("%s: %r < minimum %r" % (path, value, schema["minimum"]))
            if "maximum" in schema and value > schema["maximum"]:
                errs.append("%s: %r > maximum %r" % (path, value, schema["maximum"]))
            if "exclusiveMinimum" in schema and value <= schema["exclusiveMinimum"]:
                errs.append("%s: %r <= exclusive minimum %r" % (path, value, schema["exclusiveMinimum"]))
            if "exclusiveMaximum" in schema and value >= schema["exclusiveMaximum"]:
                errs.append("%s: %r >= exclusive maximum %r" % (path, value, schema["exclusiveMaximum"]))
        if isinstance(value, dict):
            props = schema.get("properties", {})
            for key in schema.get("required", []):
                if key not in value:
                    errs.append("%s: missing required key %r" % (path, key))
            for key, item in value.items():
                if key in props:
                    errs += self.errors(item, props[key], "%s.%s" % (path, key))
                elif "additionalProperties" in schema:
                    errs += self.errors(item, schema["additionalProperties"], "%s.%s" % (path, key))
        if isinstance(value, list):
            prefix = schema.get("prefixItems", [])
            for i, item in enumerate(value):
                sub = prefix[i] if i < len(prefix) else schema.get("items", True)
                errs += self.errors(item, sub, "%s[%d]" % (path, i))
            if "minItems" in schema and len(value) < schema["minItems"]:
                errs.append("%s: fewer than %d items" % (path, schema["minItems"]))
            if "maxItems" in schema and len(value) > schema["maxItems"]:
                errs.append("%s: more than %d items" % (path, schema["maxItems"]))
        for sub in schema.get("allOf", []):
            errs += self.errors(value, sub, path)
        if "anyOf" in schema and not any(not self.errors(value, s, path) for s in schema["anyOf"]):
            errs.append("%s: matches none of the allowed forms" % path)
        if "oneOf" in schema and sum(not self.errors(value, s, path) for s in schema["oneOf"]) != 1:
            errs.append("%s: must match exactly one of the allowed forms" % path)
        if "not" in schema and not self.errors(value, schema["not"], path):
            errs.append("%s: matches a form that is not allowed" % path)
        if "if" in schema:
            branch = "then" if not self.errors(value, schema["if"], path) else "else"
            if branch in schema:
                errs += self.errors(value, schema[branch], path)
        return errs


def _reject_constant(name):
    raise ValueError("%s is not a JSON number; write a finite number" % name)


def make_validator(schema, builtin):
    if not builtin:
        try:
            import jsonschema  # optional
            v = jsonschema.Draft202012Validator(schema)
            jsonschema.Draft202012Validator.check_schema(schema)

            def check(doc):
                return ["%s: %s" % (e.json_path, e.message) for e in v.iter_errors(doc)]
            return check, "jsonschema"
        except ImportError:
            pass
    mini = MiniValidator(schema)
    return mini.errors, "built-in validator"


def main(argv):
    blot = None
    builtin = False
    files = []
    i = 0
    while i < len(argv):
        if argv[i] == "--blot":
            blot = argv[i + 1]
            i += 2
            continue
        if argv[i] == "--builtin":
            builtin = True
        else:
            files.append(argv[i])
        i += 1
    if not files:
        files = sorted(glob.glob(os.path.join(REPO, "scenes", "*.json")))
    with open(SCHEMA) as f:
        schema = json.load(f)
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 20000))  # deep trees recurse
    check, how = make_validator(schema, builtin)
    failed = 0
    for path in files:
        name = os.path.relpath(path)
        try:
            with open(path, encoding="utf-8") as f:
                doc = json.load(f, parse_constant=_reject_constant)
            errs = check(doc)
        except (OSError, ValueError) as e:
            errs = [str(e)]
        if blot and not errs:
            r = subprocess.run([blot, "info", path], capture_output=True, text=True)
            if r.returncode != 0:
                errs = [r.stderr.strip()]
        if errs:
            failed += 1
            print("FAIL %s" % name)
            for e in errs[:10]:
                print("     " + e)
        else:
            print("ok   %s" % name)
    print("%d of %d files pass (%s%s)" % (len(files) - failed, len(files), how,
                                          ", and blot info" if blot else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
