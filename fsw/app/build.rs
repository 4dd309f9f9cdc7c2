//! Captures the git commit of the build (`ZULU_GIT_COMMIT`, for `--version`).

#[path = "../../harness/build_git_commit.rs"]
mod git_commit;

fn main() {
    git_commit::emit();
}
