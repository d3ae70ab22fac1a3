//! Pins the calling thread to one core for the timed stage ([`Pinned::one_core`]), so that
//! the scheduler does not move the timed updates between cores (and their caches) while they
//! run; the thread's former set of cores is restored when the guard drops. Linux only
//! (`sched_setaffinity`); elsewhere nothing is pinned and [`Pinned::core`] is `None`.

/// The calling thread pinned to one core until this drops.
#[derive(Debug)]
pub struct Pinned {
    core: Option<usize>,
    #[cfg(target_os = "linux")]
    former: Option<libc::cpu_set_t>,
}

impl Pinned {
    /// Pins the calling thread to the last core of those it may run on (the first is where
    /// the kernel puts most of its own work); `core` says which, `None` if pinning failed.
    pub fn one_core() -> Pinned {
        #[cfg(target_os = "linux")]
        {
            // SAFETY: cpu_set_t is plain data; sched_getaffinity and sched_setaffinity read and
            // write exactly size_of::<cpu_set_t>() bytes of the sets passed, for the calling
            // thread (pid 0).
            unsafe {
                let mut former: libc::cpu_set_t = std::mem::zeroed();
                if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut former) != 0 {
                    return Pinned { core: None, former: None };
                }
                let Some(core) = (0..libc::CPU_SETSIZE as usize).rev().find(|&c| libc::CPU_ISSET(c, &former)) else {
                    return Pinned { core: None, former: None };
                };
                let mut one: libc::cpu_set_t = std::mem::zeroed();
                libc::CPU_SET(core, &mut one);
                if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &one) != 0 {
                    return Pinned { core: None, former: None };
                }
                Pinned { core: Some(core), former: Some(former) }
            }
        }
        #[cfg(not(target_os = "linux"))]
        {
            Pinned { core: None }
        }
    }

    /// The core the thread runs on while pinned.
    pub fn core(&self) -> Option<usize> {
        self.core
    }
}

impl Drop for Pinned {
    fn drop(&mut self) {
        #[cfg(target_os = "linux")]
        if let Some(former) = self.former.take() {
            // SAFETY: as in `one_core`; restores the set read there.
            unsafe {
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &former);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pinned, the thread runs on the named core only; dropped, on the cores it had.
    #[test]
    #[cfg(target_os = "linux")]
    fn pinning_holds_the_thread_on_one_core_and_restores_its_set() {
        let count = || {
            // SAFETY: as in `Pinned::one_core`.
            unsafe {
                let mut set: libc::cpu_set_t = std::mem::zeroed();
                assert_eq!(libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set), 0);
                libc::CPU_COUNT(&set)
            }
        };
        let before = count();
        {
            let p = Pinned::one_core();
            assert!(p.core().is_some());
            assert_eq!(count(), 1);
        }
        assert_eq!(count(), before);
    }
}
