"""The folder, relative to an install prefix, where that prefix's Python finds packages.

Run by cmake --install with the prefix: a virtual environment's site-packages (the prefix holds
pyvenv.cfg), Debian's dist-packages for /usr/local and /usr (what Debian's python3 has on
sys.path), else sysconfig's posix_prefix platlib (lib/python3.X/site-packages).
"""
import os
import sys
import sysconfig


def site_folder(prefix: str) -> str:
    prefix = os.path.abspath(prefix)
    schemes = sysconfig.get_scheme_names()
    if os.path.exists(os.path.join(prefix, "pyvenv.cfg")):
        scheme, base = "venv" if "venv" in schemes else "posix_prefix", prefix
    elif prefix == "/usr/local" and "posix_local" in schemes:
        scheme, base = "posix_local", "/usr"  # Debian's: {base}/local/lib/python3.X/dist-packages
    elif prefix == "/usr" and "deb_system" in schemes:
        scheme, base = "deb_system", prefix
    else:
        scheme, base = "posix_prefix", prefix
    path = sysconfig.get_path("platlib", scheme, vars={"base": base, "platbase": base})
    return os.path.relpath(path, prefix)


if __name__ == "__main__":
    print(site_folder(sys.argv[1]))
