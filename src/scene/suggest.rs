//! "Did you mean": the valid name nearest to a misspelt one, for the
//! messages of unknown keys and values.

/// Other names people give vitrum's keys and values, each with the one
/// vitrum uses (the Phong exponent is `p`, as in the model).
const ALIASES: &[(&str, &str)] = &[
    ("phong", "p"),
    ("exponent", "p"),
    ("shininess", "p"),
    ("specular", "ks"),
    ("diffuse", "kd"),
    ("colour", "color"),
    ("index", "ior"),
    ("eta", "ior"),
    ("refraction", "ior"),
    ("depth", "max_depth"),
    ("sphere", "ellipsoid"),
    ("ring", "disk"),
    ("disc", "disk"),
    ("cube", "box"),
    ("cuboid", "box"),
    ("slab", "box"),
    ("rod", "cylinder"),
    ("tube", "cylinder"),
    ("target", "look_at"),
    ("center", "look_at"),
    ("from", "eye"),
    ("light", "lights"),
    ("object", "objects"),
    ("material", "materials"),
];

/// The candidate nearest to `given`: an alias first, then the closest
/// spelling within a third of the name's length (at least one edit).
pub fn nearest<'a>(given: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let candidates: Vec<&str> = candidates.into_iter().collect();
    let lower = given.to_ascii_lowercase();
    if let Some(&(_, to)) = ALIASES.iter().find(|(from, _)| *from == lower)
        && let Some(c) = candidates.iter().find(|c| **c == to)
    {
        return Some(c);
    }
    let budget = (given.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .filter(|c| *c != given)
        .map(|c| {
            (
                strsim::damerau_levenshtein(&lower, &c.to_ascii_lowercase()),
                c,
            )
        })
        .filter(|&(d, _)| d <= budget)
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// `"; did you mean `x`?"` when a candidate is near, else nothing.
pub fn did_you_mean<'a>(given: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    nearest(given, candidates).map_or(String::new(), |c| format!("; did you mean `{c}`?"))
}

#[cfg(test)]
mod tests {
    use super::nearest;

    #[test]
    fn aliases_and_spellings() {
        let material = ["color", "kd", "ks", "p", "ior", "attenuation", "texture"];
        assert_eq!(nearest("phong", material), Some("p"));
        assert_eq!(nearest("colour", material), Some("color"));
        assert_eq!(nearest("atenuation", material), Some("attenuation"));
        assert_eq!(nearest("roughness", material), None);
        let kinds = ["triangle", "ellipsoid", "hyperboloid", "disk"];
        assert_eq!(nearest("elipsoid", kinds), Some("ellipsoid"));
        assert_eq!(nearest("Triangle", kinds), Some("triangle"));
        // An alias whose target is not a candidate suggests nothing from it.
        assert_eq!(nearest("phong", kinds), None);
    }
}
