from biped import codegen


def test_generated_source_is_up_to_date():
    """Regenerating from biped.equations changes nothing (run `make generate` after editing it)."""
    for name, text in codegen.generate().items():
        assert (codegen.GENERATED / name).read_text() == text, f"biped/generated/{name} is stale"


def test_scalar_and_batched_share_one_body():
    texts = codegen.generate()
    scalar = texts["scalar.py"].split("import cos, sin", 1)[1]
    batched = texts["batched.py"].split("import cos, sin", 1)[1]
    assert scalar == batched
