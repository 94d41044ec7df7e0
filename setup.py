"""Package layout: kernels/ sits at the top of the repository but installs as
luxwarp.kernels (a bare top-level "kernels" module would clash with an
unrelated PyPI package). Everything else is in pyproject.toml."""

from setuptools import find_packages, setup

packages = find_packages(include=["luxwarp", "luxwarp.*"])
packages += ["luxwarp.kernels"] + ["luxwarp.kernels." + p for p in find_packages("kernels")]
setup(packages=packages, package_dir={"luxwarp.kernels": "kernels"},
      package_data={"luxwarp": ["data/*.json", "data/*.npz"]})
