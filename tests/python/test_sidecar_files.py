"""A body model's sidecar lists every file the browser's worker loads on each backend, with its size
(export_onnx.write_sidecar; web/lib/model/models.ts checks the list, the library counts progress by it)."""
import json
from pathlib import Path

from bodiffusion.browser.export_onnx import files_by_backend, write_sidecar

MODELS = Path(__file__).parents[2] / "public" / "models"


def test_the_list_follows_the_variant_and_the_contact_model(tmp_path):
    for name, size in (("m.onnx", 10), ("m.int8.onnx", 4), ("contact.onnx", 3), ("contact.json", 2)):
        (tmp_path / name).write_bytes(b"x" * size)
    write_sidecar(tmp_path / "m.json", {"name": "m", "kind": "diffusion", "files": {"stale": []}})
    assert json.loads((tmp_path / "m.json").read_text())["files"] == {"webgpu": [{"name": "m.onnx", "bytes": 10}],
                                                                   "wasm": [{"name": "m.onnx", "bytes": 10}]}
    write_sidecar(tmp_path / "m.json", {"name": "m", "wasm_variant": "m.int8.onnx", "contact_model": "contact.onnx"})
    side = json.loads((tmp_path / "m.json").read_text())
    assert list(side)[-1] == "files"
    assert side["files"]["webgpu"] == [{"name": "m.onnx", "bytes": 10}, {"name": "contact.json", "bytes": 2},
                                       {"name": "contact.onnx", "bytes": 3}]
    assert [f["name"] for f in side["files"]["wasm"]] == ["m.int8.onnx", "contact.json", "contact.onnx"]


def test_the_shipped_sidecars_list_the_shipped_files():
    for name in ("bodiffusion", "regression"):
        side = json.loads((MODELS / f"{name}.json").read_text())
        assert side["files"] == files_by_backend(side, MODELS), name
