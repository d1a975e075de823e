format: jb-book
root: book/index
chapters:
  - file: book/01-introduction
  - file: book/02-newton
  - file: book/03-elastic-band
  - file: book/04-models-paths
  - file: book/05-pendulum
  - file: book/06-puma
  - file: book/07-optimal
  - file: book/08-extensions
  - file: book/09-real-arm
  - file: book/open-points
  - file: book/10-report
  - file: book/references
  - file: book/api
