# masl_ros: every target sets itself up (venv, pinned wheels, interface build, install).
#   make demo   bring the graph up and run a short valve-body job end to end
#   make test   the whole test suite (core, ROS graph in-process and across processes, lint)
#   make bench  the benchmarks (speed is measured here, not asserted in tests)

PYTHON ?= python3.11
VENV   := $(CURDIR)/.venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.requirements.stamp

# Every ROS process started from here: loopback discovery, the project's own domain
# (tests and demo reserve a free domain id of their own on top of this default).
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_DOMAIN_ID ?= 57
export AMENT_PREFIX_PATH := $(VENV)
export PYTHONDONTWRITEBYTECODE := 1
export OMP_NUM_THREADS ?= 1

.PHONY: venv install demo test bench clean

venv: $(STAMP)

$(STAMP): requirements.txt constraints.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check --upgrade 'pip==26.3' 'setuptools==84.2.1' 'wheel==0.48.0'
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt -c constraints.txt
	touch $@

install: venv
	tools/build.sh $(VENV)

demo: install
	$(PY) tools/demo.py

test: install
	$(PY) -m pytest test

bench: install
	for bench in benchmarks/bench_*.py; do $(PY) $$bench || exit 1; done

clean:
	rm -rf build $(VENV)
