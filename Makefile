# regrasp: the two commands are `make demo` and `make test`; each installs what it needs.
PY := .venv/bin/python
PIP := .venv/bin/pip
STAMP := .venv/.installed
export PYTHONHASHSEED := 0

.PHONY: install demo test bench lint clean

install: $(STAMP)

$(STAMP): pyproject.toml
	@# open3d needs Debian's libusb-1.0-0
	@if ! ldconfig -p | grep -q libusb-1.0.so.0; then \
	  (apt-get update -qq && apt-get install -y -qq libusb-1.0-0) || \
	  { echo "could not install libusb-1.0-0 (open3d needs it): run 'apt-get install libusb-1.0-0' as root" >&2; exit 2; }; \
	fi
	@test -x $(PY) || python3 -m venv .venv
	$(PIP) install -q --upgrade pip
	@# CPU torch first so the range in pyproject is satisfied without pulling CUDA builds
	$(PIP) install -q torch==2.13.0
	$(PIP) install -q -e '.[test,bench,cluster]'
	@touch $(STAMP)

demo: install
	.venv/bin/regrasp demo $(ARGS)

test: install
	.venv/bin/python -m pytest -q $(ARGS)

bench: install
	.venv/bin/regrasp bench driver --json runs/bench_driver.json

lint: install
	.venv/bin/ruff check .
	.venv/bin/mypy core executive skills trees drivers sim

clean:
	rm -rf .venv runs .pytest_cache .mypy_cache .ruff_cache
