//! The names of the env's choices (the Python envs' keyword values and a
//! saved state's fields), each enum's names defined once here: the binding,
//! the state text and the Python envs' checks all read them.

use super::{Autoreset, InvalidAction, Layout, Maps, Reward};

/// A choice of the env's options whose values have names.
pub trait Named: Sized + Copy + PartialEq + 'static {
    /// The option's keyword, for messages ("reward").
    const FIELD: &'static str;
    /// Every value with its name, in order.
    const ALL: &'static [(Self, &'static str)];

    /// Its name.
    fn name(self) -> &'static str;

    /// From its name; None for a name that is not one of [`Named::ALL`].
    fn parse(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(_, n)| *n == name).map(|(v, _)| *v)
    }

    /// Every name, in order.
    fn names() -> Vec<&'static str> {
        Self::ALL.iter().map(|(_, n)| *n).collect()
    }

    /// The names for a message: `"a"`, `"a" or "b"`, `"a", "b" or "c"`.
    fn allowed() -> String {
        let q: Vec<String> = Self::ALL.iter().map(|(_, n)| format!("\"{n}\"")).collect();
        match q.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
            _ => q.concat(),
        }
    }

    /// The message for a name that is not known: `reward = "x" is not known: must be "found" or "information"`.
    fn unknown(name: &str) -> String {
        format!("{} = {name:?} is not known: must be {}", Self::FIELD, Self::allowed())
    }
}

macro_rules! named {
    ($t:ty, $field:literal, $($v:ident => $n:literal),+ $(,)?) => {
        impl Named for $t {
            const FIELD: &'static str = $field;
            const ALL: &'static [(Self, &'static str)] = &[$((<$t>::$v, $n)),+];
            fn name(self) -> &'static str {
                match self {
                    $(Self::$v => $n),+
                }
            }
        }
    };
}

named!(Reward, "reward", Found => "found", Information => "information");
named!(InvalidAction, "invalid_action", Stay => "stay", Raise => "raise");
named!(Maps, "maps", Own => "own", Shared => "shared");
named!(Layout, "layout", Agents => "agents", Central => "central");
named!(Autoreset, "autoreset", NextStep => "next_step", SameStep => "same_step");

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip<T: Named + std::fmt::Debug>() {
        for &(v, n) in T::ALL {
            assert_eq!(v.name(), n);
            assert_eq!(T::parse(n), Some(v));
        }
        assert_eq!(T::parse("no such name"), None);
        let mut names = T::names();
        names.dedup();
        assert_eq!(names.len(), T::ALL.len(), "{}: names are distinct", T::FIELD);
    }

    #[test]
    fn every_name_round_trips() {
        round_trip::<Reward>();
        round_trip::<InvalidAction>();
        round_trip::<Maps>();
        round_trip::<Layout>();
        round_trip::<Autoreset>();
    }

    #[test]
    fn messages_name_the_field_and_every_choice() {
        assert_eq!(Reward::unknown("x"), "reward = \"x\" is not known: must be \"found\" or \"information\"");
        assert_eq!(Layout::allowed(), "\"agents\" or \"central\"");
    }
}
