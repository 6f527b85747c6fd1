#!/bin/sh
# Make sure a chromium for the browser tests exists (Debian's package, never a download
# by playwright). Installs it when missing and we are root; otherwise says how.
# With CI=true a missing browser is a failure, never a silent skip.
if command -v chromium >/dev/null 2>&1; then
    exit 0
fi
if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    echo "chromium is missing: installing Debian's chromium package ..."
    if ! apt-get install -y -q chromium >/dev/null 2>&1; then
        apt-get update -q >/dev/null 2>&1 && apt-get install -y -q chromium >/dev/null 2>&1
    fi
    if command -v chromium >/dev/null 2>&1; then
        exit 0
    fi
    echo "error: installing chromium with apt-get failed" >&2
    exit 1
fi
echo "chromium is missing; the browser tests need it. Install it with:" >&2
echo "    sudo apt-get install -y chromium" >&2
if [ "${CI:-}" = "true" ]; then
    echo "error: CI=true and no chromium: failing instead of skipping the browser tests" >&2
    exit 1
fi
echo "(the browser tests will be skipped)" >&2
exit 0
