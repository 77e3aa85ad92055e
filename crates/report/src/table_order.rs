//! The order of a table's rows and columns. Every table lists its conditions, sets, schedules
//! and thresholds in the order they first appear in the results, which is the spec's order
//! (conditions, then schedules, then seeds; `Spec::runs`), never sorted and never in a map's
//! order, so that a table reads like its spec and the same runs give the same bytes.

/// The distinct items of `items`, each where it first appears.
pub fn first_appearance<T: PartialEq>(items: impl IntoIterator<Item = T>) -> Vec<T> {
    let mut out = Vec::new();
    for item in items {
        if !out.contains(&item) {
            out.push(item);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_first_of_each_in_order() {
        assert_eq!(
            first_appearance(["kuka2", "nao2", "kuka2", "nao4", "nao2"]),
            ["kuka2", "nao2", "nao4"]
        );
        assert_eq!(first_appearance(Vec::<u8>::new()), Vec::<u8>::new());
    }
}
