# perception_formation: the two commands a user needs are `make demo` and `make test`.
SHELL := /bin/bash
ROS_PY := /usr/bin/python3

.PHONY: all bootstrap build test unit integration acceptance bench demo lint format clean cleanroom

all: build

bootstrap build:
	@bash tools/bootstrap.sh

test: build
	@$(ROS_PY) tools/run_tests.py

unit: build
	@$(ROS_PY) tools/run_tests.py --only unit

integration: build
	@$(ROS_PY) tools/run_tests.py --only integration

acceptance: build
	@$(ROS_PY) tools/run_tests.py --only acceptance

bench: build
	@source .catkin_ws/devel/setup.bash && $(ROS_PY) bench/run_all.py

DEMO_OUT ?= $(CURDIR)/output/demo
demo: build
	@source .catkin_ws/devel/setup.bash && rosrun perception_formation mission --out $(DEMO_OUT) $(DEMO_ARGS)

# A brand-new Debian 12 root (tools/cleanroom.sh): CLEANROOM_CMD (default `make test`) on the committed HEAD.
cleanroom:
	@bash tools/cleanroom.sh

lint:
	@$(ROS_PY) tools/run_tests.py --only lint

format: build
	@.catkin_ws/tools-venv/bin/ruff format . && .catkin_ws/tools-venv/bin/ruff check --fix .

clean:
	rm -rf .catkin_ws .venv38
	find bench/results -mindepth 1 ! -name latest.json ! -name baseline_e1dd6ef.json -delete 2>/dev/null || true
