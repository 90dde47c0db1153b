# kubectl apply -k deploy/kubernetes (after make-secret; see docs/deployment.md)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - namespace.yaml
  - configmap.yaml
  - coordinator-service.yaml
  - results-pvc.yaml
  - coordinator-job.yaml
  - worker-deployment.yaml
