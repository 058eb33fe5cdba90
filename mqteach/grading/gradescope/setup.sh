#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder's image: Python,
# bubblewrap (the sandbox, where the image allows user namespaces) and mqteach (from the
# requirements `make assign --requirement SPEC` wrote into requirements.txt).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq python3 python3-pip python3-venv bubblewrap >/dev/null
if ! grep -q '[^[:space:]]' /autograder/source/requirements.txt; then
    echo "requirements.txt is empty: assign with --requirement 'mqteach @ ...'" >&2
    exit 1
fi
python3 -m pip install --quiet --break-system-packages -r /autograder/source/requirements.txt \
    || python3 -m pip install --quiet -r /autograder/source/requirements.txt
