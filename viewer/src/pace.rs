//! How many rows the next band of a view drawn in bands takes to fill a frame's budget: from what
//! each row cost when the view was last drawn (a view moved a little costs about what it did, row
//! by row), or where that is not known, at the last band's rate but at most [`Pace::GROWTH`]
//! times its rows (before any band, the caller's guess of the rows that fit). Rows of background
//! draw in no time and rows over the eye in milliseconds each: sized by the last band's rate
//! alone, the first band of a pass, over the eye after the last pass's background rows, took
//! 1.9 s in one frame.

/// One kind of band's record.
#[derive(Clone, Debug, Default)]
pub struct Pace {
    /// Seconds each row took when last drawn (NaN: not yet), for views of this many rows.
    row_seconds: Vec<f64>,
    /// The last band's rows, and the seconds each took.
    last: Option<(u32, f64)>,
}

impl Pace {
    /// How many times the last band's rows a band reaching rows of unknown cost may take.
    pub const GROWTH: u32 = 2;

    /// Seconds row `row` of a view `height` rows high took when last drawn, if known.
    fn known(&self, row: u32, height: u32) -> Option<f64> {
        let s = *self
            .row_seconds
            .get(row as usize)
            .filter(|_| self.row_seconds.len() == height as usize)?;
        (!s.is_nan()).then_some(s)
    }

    /// Rows from `from` of a view `height` rows high that fit `budget` seconds (at least one);
    /// before any band was measured, `first` rows of unknown cost (a guess from the pixels'
    /// samples) are taken to fit.
    pub fn rows(&self, from: u32, height: u32, budget: f64, first: u32) -> u32 {
        // Unknown rows at the last band's rate (nothing known: the guess, to measure by).
        let first = first.max(1);
        let (last_rows, rate) = self
            .last
            .unwrap_or((first, budget / (f64::from(first) + 0.5)));
        let mut spent = 0.0;
        let mut to = from;
        let mut unknown = false;
        while to < height {
            let s = self.known(to, height).unwrap_or_else(|| {
                unknown = true;
                rate
            });
            if to > from
                && (spent + s > budget || (unknown && to - from >= Self::GROWTH * last_rows))
            {
                break;
            }
            spent += s;
            to += 1;
        }
        to - from
    }

    /// Whether a whole view of `height` rows fits `budget`, as far as is known.
    pub fn fits_whole(&self, height: u32, budget: f64) -> bool {
        self.last.is_some() && self.rows(0, height, budget, 1) >= height
    }

    /// The band of `rows` took `seconds`.
    pub fn measured(&mut self, rows: std::ops::Range<u32>, seconds: f64, height: u32) {
        if self.row_seconds.len() != height as usize {
            self.row_seconds = vec![f64::NAN; height as usize];
        }
        let each = seconds / rows.len().max(1) as f64;
        self.last = Some((rows.len() as u32, each));
        for r in rows {
            self.row_seconds[r as usize] = each;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_follow_the_rows_costs_as_last_drawn() {
        let mut pace = Pace::default();
        // Nothing known: the caller's guess (at least one row), to measure by.
        assert_eq!(pace.rows(0, 100, 0.05, 1), 1);
        assert_eq!(pace.rows(0, 100, 0.05, 30), 30);
        assert_eq!(pace.rows(0, 100, 0.05, 0), 1);
        assert!(!pace.fits_whole(1, 1.0), "nothing known: not whole");
        // Known only at the last band's rate, and growing at most twofold.
        pace.measured(0..1, 0.001, 100);
        assert_eq!(pace.rows(1, 100, 0.0505, 1), 2);
        pace.measured(1..21, 0.02, 100);
        assert_eq!(pace.rows(21, 100, 0.0505, 1), 40);
        assert_eq!(pace.rows(21, 100, 0.0305, 1), 30);
        // A view drawn whole: 50 rows of background (0.1 ms each), then 50 over the eye (10 ms).
        pace.measured(0..50, 0.005, 100);
        pace.measured(50..100, 0.5, 100);
        assert_eq!(
            pace.rows(0, 100, 0.05, 1),
            54,
            "the background, then 4 rows of eye"
        );
        assert_eq!(pace.rows(50, 100, 0.055, 1), 5);
        assert_eq!(pace.rows(99, 100, 0.001, 1), 1, "at least one row");
        assert!(!pace.fits_whole(100, 0.05) && pace.fits_whole(100, 1.0));
        // Another view size: back to the last band's rate and size.
        assert_eq!(pace.rows(0, 80, 0.055, 1), 5);
        assert_eq!(pace.rows(0, 80, 1.0, 1), 80, "no more than the view");
    }
}
