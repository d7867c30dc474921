#!/usr/bin/env python3
"""The MSRV check that needs no old toolchain (docs/msrv.md).

Reads `cargo metadata --locked` and fails unless
  1. every workspace crate declares the workspace's rust-version, and
  2. no locked dependency that Linux builds compile declares a rust-version above it, and
  3. the workspace's rust-version is the largest a dependency declares (the MSRV is the
     true minimum, not a guess below or above it).
Prints the dependencies that set the floor and those that declare nothing.
"""
import json
import subprocess
import sys


def version(v):
    parts = [int(x) for x in v.split(".")]
    return tuple(parts + [0] * (3 - len(parts)))


def main():
    meta = json.loads(
        subprocess.run(
            ["cargo", "metadata", "--format-version", "1", "--locked",
             "--filter-platform", "x86_64-unknown-linux-gnu"],
            check=True, capture_output=True, text=True,
        ).stdout
    )
    members = set(meta["workspace_members"])
    built = {n["id"] for n in meta["resolve"]["nodes"]}
    pkgs = [p for p in meta["packages"] if p["id"] in built]
    ours = [p for p in pkgs if p["id"] in members]
    declared = {p["rust_version"] for p in ours}
    if len(declared) != 1 or None in declared:
        sys.exit(f"workspace crates disagree on rust-version: {sorted(map(str, declared))}")
    msrv = version(declared.pop())
    deps = [p for p in pkgs if p["id"] not in members]
    with_rv = [(version(p["rust_version"]), p["name"], p["version"]) for p in deps if p["rust_version"]]
    floor = max(v for v, _, _ in with_rv)
    too_new = [d for d in with_rv if d[0] > msrv]
    fmt = lambda v: ".".join(map(str, v))
    print(f"workspace rust-version {fmt(msrv)}; {len(deps)} locked dependencies built on "
          f"x86_64 Linux, {len(with_rv)} declare a rust-version, the largest {fmt(floor)}:")
    for v, n, ver in sorted(with_rv, reverse=True):
        if v == floor:
            print(f"  {n} {ver} needs {fmt(v)}")
    silent = sorted(f"{p['name']} {p['version']}" for p in deps if not p["rust_version"])
    print(f"  declaring none ({len(silent)}, unchecked here): {', '.join(silent)}")
    if too_new:
        sys.exit("dependencies above the MSRV: " + ", ".join(f"{n} {ver} ({fmt(v)})" for v, n, ver in too_new))
    if floor < msrv:
        sys.exit(f"the MSRV {fmt(msrv)} is above every dependency's ({fmt(floor)}): "
                 "lower it to the true minimum, or say in docs/msrv.md what of ours needs it")
    print("ok: no locked dependency declares more than the MSRV, and one needs exactly it")


if __name__ == "__main__":
    main()
