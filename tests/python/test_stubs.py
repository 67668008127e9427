"""The type stubs (strata/__init__.pyi) against the module and against typed code (issue 25):
mypy's stubtest finds no difference between the stubs and what the module has at run time, and
`mypy --strict` accepts the shipped example and typed use of the API, while still catching a
real mistake (using output(), which may be None, without a check)."""

import os
import pathlib
import subprocess
import sys
import textwrap

TYPED = textwrap.dedent("""
    import strata

    def render(path: str) -> float:
        net = strata.load(path)
        net["collect"].size = (64, 48)
        net.run("compose", progress=lambda event: print(event["processor"]))
        image = net.image("compose.image")
        image.save("heart.png")
        data = net.output("compose.image")
        if isinstance(data, strata.Image):
            print(data.width)
        return float(image.color.mean())
""")

UNCHECKED = textwrap.dedent("""
    import strata

    net = strata.load("heart.json")
    net.output("compose.image").save("heart.png")
""")


def mypy(tmp_path: pathlib.Path, *files: pathlib.Path) -> subprocess.CompletedProcess:
    config = tmp_path / "mypy.ini"
    # matplotlib 3.6 ships no type information; strata's own are checked strictly.
    config.write_text("[mypy]\n[mypy-matplotlib.*]\nignore_missing_imports = True\n")
    return subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-incremental",
                           "--cache-dir", str(tmp_path / "cache"), "--config-file", str(config),
                           *map(str, files)], capture_output=True, text=True, timeout=600,
                          cwd=tmp_path, env=os.environ.copy())


def test_stubtest_finds_the_stubs_equal_to_the_module(tmp_path):
    done = subprocess.run([sys.executable, "-m", "mypy.stubtest", "strata"], capture_output=True,
                          text=True, timeout=600, cwd=tmp_path, env=os.environ.copy())
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Success" in done.stdout


def test_mypy_strict_accepts_the_example_and_typed_use(source_dir, tmp_path):
    typed = tmp_path / "typed.py"
    typed.write_text(TYPED)
    done = mypy(tmp_path, source_dir / "examples" / "python" / "protein_potential.py", typed)
    assert done.returncode == 0, done.stdout + done.stderr


def test_mypy_strict_still_catches_an_unchecked_output(tmp_path):
    unchecked = tmp_path / "unchecked.py"
    unchecked.write_text(UNCHECKED)
    done = mypy(tmp_path, unchecked)
    assert done.returncode == 1
    assert 'Item "None" of' in done.stdout and "has no attribute \"save\"" in done.stdout
