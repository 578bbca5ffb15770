# DAvinCi: set up, build, test and run on a fresh Debian 12 machine.
#   make demo   set up if needed, then run the main job on the embedded default
#   make test   set up if needed, then run the whole test suite
#   make shell  a shell where rosrun/roslaunch davinci and the davinci CLI work
#   make bench  benchmarks (not part of make test)
SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
VENV := $(ROOT)/.venv
WS := $(ROOT)/.ws
STAMPS := $(ROOT)/.stamps
# Debian's ROS 1 is built for /usr/bin/python3 (the venv is made from it): keep it ahead of pyenv.
export PATH := $(VENV)/bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin:$(PATH)
export DEBIAN_FRONTEND := noninteractive

APT_PACKAGES := ros-core-dev catkin rosbash ros-message-generation ros-message-runtime \
	python3-rospy python3-rosbag python3-roslaunch python3-rosservice python3-rostopic \
	python3-rostest python3-std-msgs python3-sensor-msgs python3-nav-msgs python3-geometry-msgs \
	python3-tf2-msgs python3-rosgraph-msgs python3-std-srvs libroscpp-dev librosbag-dev libsensor-msgs-dev \
	libnav-msgs-dev libgeometry-msgs-dev libtf2-msgs-dev python3-venv python3-dev \
	build-essential cmake openssl
APT_PACKAGES += chromium  # headless browser for the gateway's web page tests
APT_PACKAGES += python3-diagnostic-msgs python3-stereo-msgs python3-trajectory-msgs \
	python3-visualization-msgs  # message types of rosbridge's conversion test cases
SETUP_STAMPS := $(STAMPS)/apt $(STAMPS)/venv $(STAMPS)/catkin
PACKAGE_PARTS := package.xml CMakeLists.txt setup.py msg srv src scripts launch

# Each part of the system adds what it needs to set up (apt packages, stamps) in its own file.
-include hadoop/hadoop.mk

.PHONY: setup demo test bench shell lint clean
setup: $(SETUP_STAMPS)

$(STAMPS):
	mkdir -p $@

# Installs only what is missing, so a second run costs one dpkg query.
$(STAMPS)/apt: Makefile $(wildcard hadoop/hadoop.mk) | $(STAMPS)
	missing=$$(dpkg-query -W -f='$${Package} $${db:Status-Status}\n' $(APT_PACKAGES) 2>/dev/null \
	  | awk '$$2 != "installed" {print $$1}'; for p in $(APT_PACKAGES); do \
	  dpkg-query -W $$p >/dev/null 2>&1 || echo $$p; done | sort -u); \
	if [ -n "$$missing" ]; then \
	  echo "apt: installing $$missing"; apt-get update -qq; \
	  apt-get install -y -qq --no-install-recommends $$missing; fi
	touch $@

$(STAMPS)/venv: requirements.txt $(STAMPS)/apt
	[ -x $(VENV)/bin/python ] || /usr/bin/python3 -m venv --system-site-packages $(VENV)
	$(VENV)/bin/pip install -q --disable-pip-version-check -r requirements.txt
	# `import davinci` (with its generated messages) from the venv, even without sourcing ROS.
	site=$$($(VENV)/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])'); \
	printf '%s\n' $(WS)/devel/lib/python3/dist-packages > $$site/davinci.pth
	printf '#!%s\nfrom davinci.cli import main\n\nif __name__ == "__main__":\n    raise SystemExit(main())\n' $(VENV)/bin/python \
	  > $(VENV)/bin/davinci && chmod +x $(VENV)/bin/davinci
	touch $@

$(STAMPS)/catkin: CMakeLists.txt package.xml setup.py $(wildcard msg/*.msg srv/*.srv scripts/* src/*.cpp) $(STAMPS)/venv
	# The package in the workspace is a directory of links to the package's parts, not a link to
	# the repository, which holds the workspace: rosrun's `find -L` would loop through it.
	mkdir -p $(WS)/src/davinci
	for part in $(PACKAGE_PARTS); do ln -sfn $(ROOT)/$$part $(WS)/src/davinci/$$part; done
	# --force-cmake: the GLOBs of msg/, srv/ and scripts/ are evaluated only when cmake runs.
	cd $(WS) && PATH=/usr/bin:/bin catkin_make --force-cmake -DPYTHON_EXECUTABLE=$(VENV)/bin/python3 \
	  -DCATKIN_ENABLE_TESTING=OFF > $(WS)/build.log 2>&1 || { tail -40 $(WS)/build.log; exit 1; }
	touch $@

demo: setup
	source $(ROOT)/env.sh && davinci demo

test: setup $(STAMPS)/kernels
	source $(ROOT)/env.sh && python -m pytest test/

# The server's kernels compiled into the in-tree cache once per change of the sources, not
# inside a test's first request, which waits at most 30 s (davinci.server.warm_up).
$(STAMPS)/kernels: $(shell find $(ROOT)/src/davinci -name '*.py') $(SETUP_STAMPS)
	source $(ROOT)/env.sh && python -m davinci.server.warm_up
	touch $@

bench: setup
	source $(ROOT)/env.sh && python -m davinci.bench

lint: setup
	$(VENV)/bin/ruff check src test scripts
	$(VENV)/bin/ruff format --check src test

shell: setup
	@echo "DAvinCi shell: rosrun/roslaunch davinci and the davinci CLI work here (exit to leave)."
	bash --rcfile <(echo 'source ~/.bashrc 2>/dev/null; source $(ROOT)/env.sh; PS1="(davinci) $$PS1"') -i

clean:
	rm -rf $(WS) $(STAMPS)
