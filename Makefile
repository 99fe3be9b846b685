# Developer shortcuts. The README's two commands are the reference; CI runs .ci/run.
VENV ?= .venv
PY := $(VENV)/bin/python

.PHONY: install demo test lint fmt

$(PY):
	python3 -m venv $(VENV)

install: $(PY)
	$(VENV)/bin/pip install '.[test]'

demo: install
	$(VENV)/bin/utilitor drive --preset ivwan --demo --out runs/demo

test: install
	cargo test
	$(VENV)/bin/pytest

lint: $(PY)
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets -- -D warnings
	$(VENV)/bin/ruff check python tests
	$(VENV)/bin/ruff format --check python tests
	$(PY) -m mypy.stubtest utilitor._core

fmt:
	cargo fmt --all
	$(VENV)/bin/ruff format python tests
