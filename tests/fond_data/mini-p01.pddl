(define (problem mini-1) (:domain mini) (:init (a)) (:goal (g)))
