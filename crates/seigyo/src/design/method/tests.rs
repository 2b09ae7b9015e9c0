use super::*;

#[test]
fn the_method_names_are_the_serde_tags() {
    // MethodKind's table and Method's tags come from one macro list; check the generated pair agrees
    for (k, n) in MethodKind::ALL.iter().zip(MethodKind::NAMES) {
        assert_eq!(k.name(), *n);
    }
    assert_eq!(MethodKind::NAMES.len(), 6);
    assert_eq!(TuneRule::parse("zn-ultimate"), Ok(TuneRule::ZnUltimate));
    assert_eq!(
        TuneRule::parse("zn"),
        Err(Error::InvalidInput(
            "unknown rule 'zn' (zn-ultimate, zn-step, takahashi, cohen-coon, chr, amigo, simc, imc, kitamori, loopshape, optimal, spec)".into()
        ))
    );
}
