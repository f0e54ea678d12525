# viscogrow in a container: Debian's DOLFINx stack, the same install script as on a machine.
#   docker build -t viscogrow .                            # Debian 12, DOLFINx 0.5.2
#   docker build --build-arg DEBIAN=trixie -t viscogrow .  # Debian 13, DOLFINx 0.9
#   docker run --rm viscogrow                              # runs the test suite
ARG DEBIAN=bookworm
FROM debian:${DEBIAN}
WORKDIR /opt/viscogrow
COPY . .
RUN rm -rf .venv && bash install.sh
CMD ["bash", "-c", "bash install.sh && .venv/bin/python -m pytest"]
